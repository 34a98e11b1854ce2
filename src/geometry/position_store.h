// Where the geometry coder keeps the positions it predicts from, 3 values per vertex. The
// predictor and the mirror index read them through operator[] (as int64 or double), the coder
// writes them through set(); the element type is a memory decision, never a numeric one:
//
// * IntVector<E>: integers in a std::vector<E>, int64_t for decimal grids (up to 10^15), int32_t
//   for quantized grids (at most 30 bits).
// * IntsInFloats: a quantized decoder's grid integers held, as int32 bit patterns, in the float
//   output array itself; the conversion to floats then happens in place (dequantize()), so the
//   decoder needs no second array of 12 or 24 bytes per vertex.
// * FloatsAsDoubles: float32 values read as the double the float predictor computes in (a
//   non-finite value reads as 0), instead of a parallel array of doubles.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

namespace quadzip::geom {

template <class E>
class IntVector {
 public:
  explicit IntVector(std::vector<E>& v) : v_(v), p_(v.data()) {}
  int64_t operator[](size_t i) const { return p_[i]; }
  void set(size_t i, int64_t x) { p_[i] = static_cast<E>(x); }
  size_t size() const { return v_.size(); }
  void reserve(size_t n) { v_.reserve(n), p_ = v_.data(); }
  void resize(size_t n) { v_.resize(n), p_ = v_.data(); }

 private:
  std::vector<E>& v_;
  E* p_;
};

// The float of a quantized grid integer x on an axis starting at min: one formula, so that
// every store decodes to the same floats.
inline float grid_float(int64_t x, float min, double step) { return float(double(min) + double(x) * step); }

class IntsInFloats {
 public:
  explicit IntsInFloats(std::vector<float>& v) : v_(v), p_(v.data()) {}
  // memcpy, not a cast: the float objects' bytes carry the integers (no aliasing of types).
  int64_t operator[](size_t i) const {
    int32_t x;
    std::memcpy(&x, p_ + i, 4);
    return x;
  }
  void set(size_t i, int64_t x) {
    const int32_t y = static_cast<int32_t>(x);
    std::memcpy(p_ + i, &y, 4);
  }
  size_t size() const { return v_.size(); }
  void reserve(size_t n) { v_.reserve(n), p_ = v_.data(); }
  void resize(size_t n) { v_.resize(n), p_ = v_.data(); }
  // The grid value q of every coordinate becomes the float min[axis] + q * step, in place.
  void dequantize(const float min[3], double step) {
    for (size_t i = 0; i < v_.size(); ++i) p_[i] = grid_float((*this)[i], min[i % 3], step);
  }

 private:
  std::vector<float>& v_;
  float* p_;
};

// The store over a std::vector<E>: E = float means IntsInFloats.
template <class E>
using IntStoreOf = std::conditional_t<std::is_same_v<E, float>, IntsInFloats, IntVector<E>>;

class FloatsAsDoubles {
 public:
  explicit FloatsAsDoubles(const std::vector<float>& v) : p_(v.data()) {}
  double operator[](size_t i) const {
    const float f = p_[i];
    return std::isfinite(f) ? double(f) : 0.0;
  }

 private:
  const float* p_;
};

}  // namespace quadzip::geom
