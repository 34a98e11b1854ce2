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

struct StitchReader::State {
  entropy::DecodeIo io;
  StitchModels models;
  uint32_t parts = 0, read = 0;
  uint64_t given = 0, copies = 0, budget = 0;
  State(uint32_t n, uint64_t max_copies, std::span<const uint8_t> coded) : io(coded), parts(n), budget(max_copies) {}
};

StitchReader::StitchReader(std::unique_ptr<State> s) : state_(std::move(s)) {}
StitchReader::StitchReader(StitchReader&&) noexcept = default;
StitchReader& StitchReader::operator=(StitchReader&&) noexcept = default;
StitchReader::~StitchReader() = default;

Result<StitchReader> StitchReader::open(std::span<const uint8_t> section, uint64_t max_copies) {
  QZ_TRY_ASSIGN(parts, stitch_part_count(section));
  core::ByteReader in(section);
  (void)in.varint();
  return StitchReader(std::make_unique<State>(parts, max_copies, in.bytes(in.remaining())));
}

uint32_t StitchReader::part_count() const { return state_->parts; }
uint32_t StitchReader::parts_read() const { return state_->read; }
uint64_t StitchReader::given() const { return state_->given; }
uint64_t StitchReader::copies() const { return state_->copies; }

Result<std::vector<Copy>> StitchReader::next(uint32_t vertex_count) {
  State& s = *state_;
  if (s.read == s.parts) return make_error(Error::kCorrupt, "more parts than the parts section declares");
  const uint32_t p = s.read++;
  std::vector<Copy> copies;
  // Targets: any vertex an earlier part owns, or one this part owns (another fan of a vertex
  // it holds twice); the latter are checked once the part's count of owned vertices is known.
  const uint64_t before = s.budget;
  if (!code_part(s.io, s.models, {}, &copies, vertex_count, s.given + vertex_count, s.budget))
    return make_error(s.io.ran_out() ? Error::kTruncated : Error::kCorrupt, "bad vertex copies in part " + std::to_string(p + 1));
  s.copies += before - s.budget;
  const uint64_t owned = vertex_count - copies.size();
  for (const Copy& c : copies)
    if (c.target >= s.given + owned)
      return make_error(Error::kCorrupt, "a vertex copy in part " + std::to_string(p + 1) + " names no vertex");
  s.given += owned;
  if (s.given > 0xfffffffeull) return make_error(Error::kCorrupt, "too many vertices in the parts");
  return copies;
}

std::optional<Status> StitchReader::finish() const {
  if (state_->read != state_->parts) return make_error(Error::kCorrupt, "part count does not match the parts");
  if (state_->io.ran_out()) return make_error(Error::kTruncated, "parts section truncated");
  return std::nullopt;
}

Result<Stitch> read_stitch(std::span<const uint8_t> section, std::span<const uint32_t> vertex_counts,
                           uint64_t max_copies, std::vector<uint64_t>* first_global) {
  QZ_TRY_ASSIGN(reader, StitchReader::open(section, max_copies));
  if (reader.part_count() != vertex_counts.size()) return make_error(Error::kCorrupt, "part count does not match the parts");
  Stitch s;
  s.copies.reserve(vertex_counts.size());
  first_global->assign(1, 0);
  for (uint32_t count : vertex_counts) {
    QZ_TRY_ASSIGN(copies, reader.next(count));
    s.copies.push_back(std::move(copies));
    first_global->push_back(reader.given());
  }
  if (auto e = reader.finish()) return *e;
  return s;
}

}  // namespace quadzip::chunks
