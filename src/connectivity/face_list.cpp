#include "connectivity/face_list.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include "core/byte_io.h"
#include "core/status.h"
#include "entropy/coder_io.h"
#include "entropy/gamma.h"

namespace quadzip::conn {
namespace {

constexpr uint32_t kMaxLag = 16;
constexpr int kCornerClasses = 4;  // corners 0, 1, 2 and the rest of a face
constexpr uint32_t kMaxVertices = 0x7fffffffu;  // steps fit 32 bits zigzagged
// A section's faces and corners are bounded by its size, so that a forged one cannot make the
// decoder allocate more than a few hundred bytes per byte it has: at most 64 per byte of coded
// data. A corner costs at least one adaptive decision, which at the models' limit is a few
// ten-thousandths of a bit, so the encoder pads the coded bytes with zeros (never read) where a
// very regular soup would pass the bound (igl_cube_40k: 11 corners per byte).
constexpr uint64_t kCornersPerByte = 64;

struct Models {
  entropy::AdaptiveBit same_degree;
  entropy::AdaptiveGamma degree;
  entropy::AdaptiveBit hit[kCornerClasses];
  entropy::AdaptiveGamma step[kCornerClasses];
};

template <class Io>
bool failed(const Io& io) {
  if constexpr (Io::kEncoding) return false;
  else return io.failed;
}

uint32_t zigzag(int64_t s) { return uint32_t(s >= 0 ? uint64_t(s) << 1 : ((uint64_t(-(s + 1)) << 1) | 1)); }
int64_t unzigzag(uint32_t z) { return (z & 1) ? -int64_t(z >> 1) - 1 : int64_t(z >> 1); }

// A corner's base (FORMAT.md 14): the same corner of the face `lag` back if it has one, else
// the corner before it, else the last corner before the face, else 0.
struct Behind {
  uint32_t back = 0, degree = 0;  // the face `lag` back: its first corner and degree (0: none)
  Behind(uint32_t lag, uint64_t f, const std::vector<uint32_t>& offsets) {
    if (f >= lag) back = offsets[f - lag], degree = offsets[f - lag + 1] - back;
  }
  int64_t base(const std::vector<uint32_t>& corners, uint32_t begin, uint32_t j) const {
    return j < degree ? corners[back + j] : j > 0 ? corners[begin + j - 1] : begin > 0 ? corners[begin - 1] : 0;
  }
};

// Codes nf faces (FORMAT.md 14). Encoding reads `corners` and `offsets`; decoding appends to
// them, at most corner_limit corners, and returns false on a value no encoder writes.
template <class Io>
bool code_faces(Io& io, uint32_t lag, uint32_t nv, uint64_t nf, std::vector<uint32_t>& corners,
                std::vector<uint32_t>& offsets, uint64_t corner_limit) {
  Models m;
  int64_t last_step[kCornerClasses] = {0, 0, 0, 0};
  uint32_t prev_degree = 3;
  for (uint64_t f = 0; f < nf; ++f) {
    if constexpr (!Io::kEncoding)
      if ((f & 1023) == 0 && io.ran_out()) return false;
    uint32_t d = Io::kEncoding ? offsets[f + 1] - offsets[f] : 0;
    if (!io.bit(m.same_degree, d == prev_degree)) {
      d = entropy::code_gamma(io, m.degree, d - 1) + 1;  // (0: the gamma's largest value, wrapped)
      if (!Io::kEncoding && (failed(io) || d == 0 || d == prev_degree || d > corner_limit - corners.size())) return false;
    } else {
      d = prev_degree;
      if (!Io::kEncoding && d > corner_limit - corners.size()) return false;
    }
    prev_degree = d;
    const uint32_t begin = Io::kEncoding ? offsets[f] : uint32_t(corners.size());
    const Behind behind(lag, f, offsets);
    for (uint32_t j = 0; j < d; ++j) {
      const int jj = int(std::min<uint32_t>(j, kCornerClasses - 1));
      const int64_t base = behind.base(corners, begin, j);
      const int64_t pred = base + last_step[jj];
      const int64_t x = Io::kEncoding ? int64_t{corners[begin + j]} : 0;
      int64_t got;
      if (io.bit(m.hit[jj], x == pred)) {
        got = pred;
      } else {
        const int64_t s = unzigzag(entropy::code_gamma(io, m.step[jj], zigzag(x - base)));
        if (!Io::kEncoding && (failed(io) || s == last_step[jj])) return false;
        last_step[jj] = s;
        got = base + s;
      }
      if constexpr (!Io::kEncoding) {
        if (got < 0 || got >= int64_t{nv}) return false;
        corners.push_back(uint32_t(got));
      }
    }
    if constexpr (!Io::kEncoding) offsets.push_back(uint32_t(corners.size()));
  }
  return true;
}

// About what a lag costs on the first `faces` faces, in bits: a hit a tenth of a bit, a miss
// its step's gamma (twice its bit length) and the hit bit. Choosing by this instead of coding
// with each of the 16 lags cost igl_cube_40k 5 % of its face list (17,969 against 16,843 B);
// coding with each took a fifth of the encoder's time on messy fuzz input.
double lag_cost(uint32_t lag, uint64_t faces, const std::vector<uint32_t>& corners, const std::vector<uint32_t>& offsets) {
  int64_t last_step[kCornerClasses] = {0, 0, 0, 0};
  double bits = 0;
  for (uint64_t f = 0; f < faces; ++f) {
    const uint32_t begin = offsets[f], d = offsets[f + 1] - begin;
    const Behind behind(lag, f, offsets);
    for (uint32_t j = 0; j < d; ++j) {
      const int jj = int(std::min<uint32_t>(j, kCornerClasses - 1));
      const int64_t base = behind.base(corners, begin, j);
      const int64_t x = corners[begin + j];
      if (x == base + last_step[jj]) {
        bits += 0.1;
      } else {
        last_step[jj] = x - base;
        bits += 1 + 2 * double(std::bit_width(uint64_t{zigzag(x - base)} + 1));
      }
    }
  }
  return bits;
}

}  // namespace

std::vector<uint8_t> encode_face_list(const Mesh& mesh) {
  std::vector<uint32_t> corners = mesh.face_indices, offsets = mesh.face_offsets;
  if (offsets.empty()) offsets.push_back(0);
  const uint64_t nf = offsets.size() - 1;
  const uint32_t nv = uint32_t(mesh.vertex_count());
  // The lag is chosen on the first faces (a soup's period shows early), then all are coded.
  constexpr uint64_t kTrialFaces = 8192;
  uint32_t best_lag = 1;
  double best = INFINITY;
  for (uint32_t lag = 1; lag <= kMaxLag && lag <= std::max<uint64_t>(nf, 1); ++lag) {
    const double bits = lag_cost(lag, std::min(nf, kTrialFaces), corners, offsets);
    if (bits < best) best = bits, best_lag = lag;
  }
  entropy::EncodeIo io;
  code_faces(io, best_lag, nv, nf, corners, offsets, UINT64_MAX);
  std::vector<uint8_t> coded = io.rc.finish();
  const uint64_t most = std::max<uint64_t>(nf, corners.size());
  if (most > kCornersPerByte * (coded.size() + 1)) coded.resize((most + kCornersPerByte - 1) / kCornersPerByte, 0);
  core::ByteWriter out;
  out.varint(nv);
  out.varint(nf);
  out.u8(uint8_t(best_lag));
  out.bytes(coded);
  return std::move(out.buffer());
}

Result<FaceList> decode_face_list(std::span<const uint8_t> section) {
  core::ByteReader in(section);
  const uint64_t nv = in.varint(), nf = in.varint();
  const uint32_t lag = in.u8();
  if (!in.ok()) return make_error(Error::kTruncated, "face list header truncated");
  if (nv > kMaxVertices) return make_error(Error::kCorrupt, "face list vertex count too large");
  if (lag < 1 || lag > kMaxLag) return make_error(Error::kCorrupt, "face list lag out of range");
  const std::span<const uint8_t> coded = in.bytes(in.remaining());
  const uint64_t limit = std::min<uint64_t>(kCornersPerByte * (coded.size() + 1), 0xffffffffull);
  if (nf > limit) return make_error(Error::kCorrupt, "face list has more faces than its bytes can hold");
  FaceList out;
  out.vertex_count = uint32_t(nv);
  entropy::DecodeIo io(coded);
  const bool ok = code_faces(io, lag, out.vertex_count, nf, out.corners, out.offsets, limit);
  if (io.ran_out()) return make_error(Error::kTruncated, "face list ends early");
  if (!ok) return make_error(Error::kCorrupt, "bad face list value");
  return out;
}

}  // namespace quadzip::conn
