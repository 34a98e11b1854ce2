#include "chunks/stitch.h"

#include <algorithm>
#include <memory>
#include <string>

#include "core/byte_io.h"
#include "core/status.h"
#include "entropy/coder_io.h"
#include "entropy/gamma.h"

namespace quadzip::chunks {
namespace {

struct StitchModels {
  entropy::AdaptiveGamma count, gap, jump;
  entropy::AdaptiveBit hit[2], same_direction[2], jump_sign;
};

// One part's copies: encoding codes `given`, decoding appends to *decoded (targets below
// limit, at most budget copies, which it uses up). Returns false on a value no encoder writes.
template <class Io>
bool code_part(Io& io, StitchModels& m, std::span<const Copy> given, std::vector<Copy>* decoded,
               uint32_t vertex_count, uint64_t limit, uint64_t& budget) {
  const uint32_t n = entropy::code_gamma(io, m.count, uint32_t(given.size()));
  if constexpr (!Io::kEncoding) {
    if (io.failed || n > vertex_count || n > budget) return false;
    budget -= n;
    decoded->reserve(std::min<uint32_t>(n, 65536));
  }
  int64_t local = -1, target = 0, direction = 1;
  bool last_hit = false;
  for (uint32_t i = 0; i < n; ++i) {
    const Copy c = Io::kEncoding ? given[i] : Copy{};
    const uint32_t gap = entropy::code_gamma(io, m.gap, uint32_t(int64_t{c.local} - local - 1));
    local += int64_t{gap} + 1;
    // Borders run along both parts' local orders: the target is usually one step on from the
    // last one, in the last direction.
    const bool same = Io::kEncoding && int64_t{c.target} == target + direction;
    const bool flip = Io::kEncoding && int64_t{c.target} == target - direction;
    const bool hit = io.bit(m.hit[last_hit], same || flip);
    if (hit) {
      if (!io.bit(m.same_direction[last_hit], same)) direction = -direction;
      target += direction;
    } else {
      const int64_t d = int64_t{c.target} - (target + direction);  // never 0 or -2 * direction
      const bool negative = io.bit(m.jump_sign, d < 0);
      const uint32_t magnitude = entropy::code_gamma(io, m.jump, uint32_t((d < 0 ? -d : d) - 1)) + 1;
      target += direction + (negative ? -int64_t{magnitude} : int64_t{magnitude});
    }
    last_hit = hit;
    if constexpr (!Io::kEncoding) {
      if (io.failed || local >= vertex_count || target < 0 || uint64_t(target) >= limit) return false;
      if ((i & 1023) == 1023 && io.ran_out()) return false;
      decoded->push_back({uint32_t(local), uint32_t(target)});
    }
  }
  return true;
}

}  // namespace

std::vector<uint8_t> write_stitch(const Stitch& s) {
  core::ByteWriter out;
  out.varint(s.copies.size());
  entropy::EncodeIo io;
  auto models = std::make_unique<StitchModels>();
  uint64_t budget = ~uint64_t{0};
  for (const std::vector<Copy>& part : s.copies) code_part(io, *models, part, nullptr, 0, 0, budget);
  out.bytes(io.rc.finish());
  return std::move(out.buffer());
}

Result<uint32_t> stitch_part_count(std::span<const uint8_t> section) {
  core::ByteReader in(section);
  const uint64_t n = in.varint();
  if (!in.ok()) return make_error(Error::kTruncated, "parts section truncated");
  if (n == 0 || n > 0xffffffu) return make_error(Error::kCorrupt, "part count out of range");
  return uint32_t(n);
}

Result<Stitch> read_stitch(std::span<const uint8_t> section, std::span<const uint32_t> vertex_counts,
                           uint64_t max_copies, std::vector<uint64_t>* first_global) {
  QZ_TRY_ASSIGN(parts, stitch_part_count(section));
  if (parts != vertex_counts.size()) return make_error(Error::kCorrupt, "part count does not match the parts");
  core::ByteReader in(section);
  (void)in.varint();
  entropy::DecodeIo io(in.bytes(in.remaining()));
  auto models = std::make_unique<StitchModels>();
  Stitch s;
  s.copies.resize(parts);
  first_global->assign(1, 0);
  uint64_t given = 0;
  for (uint32_t p = 0; p < parts; ++p) {
    // Targets: any vertex an earlier part owns, or one this part owns (another fan of a vertex
    // it holds twice); the latter are checked once the part's count of owned vertices is known.
    if (!code_part(io, *models, {}, &s.copies[p], vertex_counts[p], given + vertex_counts[p], max_copies))
      return make_error(io.ran_out() ? Error::kTruncated : Error::kCorrupt, "bad vertex copies in part " + std::to_string(p + 1));
    const uint64_t owned = vertex_counts[p] - s.copies[p].size();
    for (const Copy& c : s.copies[p])
      if (c.target >= given + owned)
        return make_error(Error::kCorrupt, "a vertex copy in part " + std::to_string(p + 1) + " names no vertex");
    given += owned;
    first_global->push_back(given);
  }
  if (io.ran_out()) return make_error(Error::kTruncated, "parts section truncated");
  if (given > 0xfffffffeull) return make_error(Error::kCorrupt, "too many vertices in the parts");
  return s;
}

}  // namespace quadzip::chunks
