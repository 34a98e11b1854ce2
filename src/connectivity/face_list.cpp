#include "connectivity/face_list.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <unordered_map>

#include "core/byte_io.h"
#include "core/face_match.h"
#include "core/status.h"
#include "entropy/coder_io.h"
#include "entropy/gamma.h"

namespace quadzip::conn {
namespace {

constexpr uint32_t kMaxLag = 16;
constexpr uint32_t kRepeatsFlag = 0x80;  // in the lag byte: faces may repeat earlier ones
constexpr int kCornerClasses = 4;  // corners 0, 1, 2 and the rest of a face
constexpr uint32_t kMaxVertices = 0x7fffffffu;  // steps fit 32 bits zigzagged
// A section's faces and corners are bounded by its size, so that a forged one cannot make the
// decoder allocate more than a few hundred bytes per byte it has: at most 64 per byte of coded
// data. A corner costs at least one adaptive decision, which at the models' limit is a few
// ten-thousandths of a bit, so the encoder pads the coded bytes with zeros (never read) where a
// very regular soup would pass the bound (igl_cube_40k: 11 corners per byte).
constexpr uint64_t kCornersPerByte = 64;

struct Models {
  // A face that repeats an earlier one (double-sided models write each face twice, turned;
  // tetrahedra share theirs): which one back, turned or not, from which corner.
  entropy::AdaptiveBit repeat[2], same_back, in_step, turned, same_rotation;
  entropy::AdaptiveGamma back, rotation;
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

// A face as a repeat of the face `back` faces before it: its corner j is that face's corner
// (rotation + j) mod d, or (rotation - j) mod d turned.
struct Repeat {
  uint32_t back = 0, rotation = 0;  // back 0: no repeat
  bool turned = false;
};

// The encoder's repeats: per face, the latest earlier face with the same corners up to rotation
// and turning, preferring the one as far back as the previous repeat's.
std::vector<Repeat> find_repeats(const std::vector<uint32_t>& corners, const std::vector<uint32_t>& offsets) {
  const size_t nf = offsets.size() - 1;
  std::vector<Repeat> out(nf);
  std::unordered_map<uint64_t, uint32_t> latest;  // hash of the sorted corners -> face
  std::vector<uint32_t> scratch;
  auto face = [&](uint32_t f) {
    return std::span<const uint32_t>(corners.data() + offsets[f], offsets[f + 1] - offsets[f]);
  };
  auto matches = [&](uint32_t f, uint32_t g, Repeat& r) {
    const auto m = core::match_face(face(f), face(g));
    if (m) r = {f - g, m->rotation, m->turned};
    return m.has_value();
  };
  uint32_t last_back = 1;
  for (uint32_t f = 0; f < nf; ++f) {
    const uint64_t h = core::corner_set_hash(face(f), scratch);
    Repeat r;
    if (f >= last_back && matches(f, f - last_back, r)) {
      out[f] = r;
    } else if (auto it = latest.find(h); it != latest.end() && matches(f, it->second, r)) {
      out[f] = r;
    }
    if (out[f].back) last_back = out[f].back;
    latest[h] = f;
  }
  return out;
}

// Codes nf faces (FORMAT.md 14). Encoding reads `corners` and `offsets` (and the repeats
// found in them); decoding appends to them, at most corner_limit corners, and returns false on
// a value no encoder writes.
template <class Io>
bool code_faces(Io& io, uint32_t lag, uint32_t nv, uint64_t nf, std::vector<uint32_t>& corners,
                std::vector<uint32_t>& offsets, uint64_t corner_limit, bool with_repeats,
                const std::vector<Repeat>& repeats = {}) {
  Models m;
  int64_t last_step[kCornerClasses] = {0, 0, 0, 0};
  uint32_t prev_degree = 3, last_back = 1, last_rotation = 0;
  // The previous repeat's face and the step from the one before: blocks of repeats run over
  // their faces in order, so the next face is often that step on.
  uint64_t last_face = 0, face_step = 1;
  bool prev_repeat = false;
  for (uint64_t f = 0; f < nf; ++f) {
    if constexpr (!Io::kEncoding)
      if ((f & 1023) == 0 && io.ran_out()) return false;
    if (with_repeats && f > 0) {
      const Repeat want = Io::kEncoding ? repeats[f] : Repeat{};
      prev_repeat = io.bit(m.repeat[prev_repeat], want.back != 0);
      if (prev_repeat) {
        uint32_t back = last_back;
        const uint64_t stepped = last_face + face_step;  // < f: faces only repeat earlier ones
        const bool step_ok = stepped < f && f - stepped != last_back;
        if (!io.bit(m.same_back, want.back == last_back)) {
          if (step_ok && io.bit(m.in_step, f - want.back == stepped)) {
            back = uint32_t(f - stepped);
          } else {
            back = entropy::code_gamma(io, m.back, want.back - 1) + 1;
            if (!Io::kEncoding && (failed(io) || back == 0 || back == last_back || (step_ok && f - back == stepped)))
              return false;
          }
        }
        if (back > f) return false;
        const uint64_t face = f - back;
        face_step = face > last_face ? face - last_face : 1, last_face = face;
        const bool turned = io.bit(m.turned, want.turned);
        const uint32_t g = uint32_t(f - back), gb = offsets[g], d = offsets[g + 1] - gb;
        uint32_t rot = last_rotation;
        if (!io.bit(m.same_rotation, want.rotation == last_rotation)) {
          rot = entropy::code_gamma(io, m.rotation, want.rotation);
          if (!Io::kEncoding && (failed(io) || rot == last_rotation)) return false;
        }
        if (rot >= d) return false;
        last_back = back, last_rotation = rot, prev_degree = d;
        if constexpr (!Io::kEncoding) {
          if (d > corner_limit - corners.size()) return false;
          for (uint32_t j = 0; j < d; ++j) corners.push_back(corners[gb + (turned ? (rot + d - j % d) % d : (rot + j) % d)]);
          offsets.push_back(uint32_t(corners.size()));
        }
        continue;
      }
    }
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
  // Repeats are coded where there are any (a bit per face would cost the others).
  const std::vector<Repeat> repeats = find_repeats(corners, offsets);
  const bool with_repeats = std::any_of(repeats.begin(), repeats.end(), [](const Repeat& r) { return r.back != 0; });
  code_faces(io, best_lag, nv, nf, corners, offsets, UINT64_MAX, with_repeats, repeats);
  std::vector<uint8_t> coded = io.rc.finish();
  const uint64_t most = std::max<uint64_t>(nf, corners.size());
  if (most > kCornersPerByte * (coded.size() + 1)) coded.resize((most + kCornersPerByte - 1) / kCornersPerByte, 0);
  core::ByteWriter out;
  out.varint(nv);
  out.varint(nf);
  out.u8(uint8_t(best_lag | (with_repeats ? kRepeatsFlag : 0)));
  out.bytes(coded);
  return std::move(out.buffer());
}

Result<FaceList> decode_face_list(std::span<const uint8_t> section) {
  core::ByteReader in(section);
  const uint64_t nv = in.varint(), nf = in.varint();
  const uint32_t lag_byte = in.u8(), lag = lag_byte & ~kRepeatsFlag;
  if (!in.ok()) return make_error(Error::kTruncated, "face list header truncated");
  if (nv > kMaxVertices) return make_error(Error::kCorrupt, "face list vertex count too large");
  if (lag < 1 || lag > kMaxLag) return make_error(Error::kCorrupt, "face list lag out of range");
  const std::span<const uint8_t> coded = in.bytes(in.remaining());
  const uint64_t limit = std::min<uint64_t>(kCornersPerByte * (coded.size() + 1), 0xffffffffull);
  if (nf > limit) return make_error(Error::kCorrupt, "face list has more faces than its bytes can hold");
  FaceList out;
  out.vertex_count = uint32_t(nv);
  entropy::DecodeIo io(coded);
  const bool ok = code_faces(io, lag, out.vertex_count, nf, out.corners, out.offsets, limit, (lag_byte & kRepeatsFlag) != 0);
  if (io.ran_out()) return make_error(Error::kTruncated, "face list ends early");
  if (!ok) return make_error(Error::kCorrupt, "bad face list value");
  return out;
}

}  // namespace quadzip::conn
