// StreamDecoder: decode_parts() fed the bytes as they arrive. The container is read as it
// comes (header, then section by section); a stream in parts hands each part to
// chunks::PartStream as soon as its connectivity and geometry sections are both here (copied
// out of the arrival buffer), decoded as soon as there are as many such parts as threads, and
// drops their bytes once decoded: what is held is the parts section, a part per thread and the
// sections still arriving. Any other stream is kept whole and decoded at finish().
#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>

#include "chunks/chunked_decoder.h"
#include "core/byte_io.h"
#include "core/crc32.h"
#include "core/parallel.h"
#include "core/status.h"
#include "quadzip/quadzip.h"
#include "stream/container.h"

namespace quadzip {
namespace {

// Counts the parts handed on (StreamDecoder::parts_done()).
struct CountingSink : PartSink {
  PartSink& to;
  uint32_t parts = 0;
  explicit CountingSink(PartSink& sink) : to(sink) {}
  bool begin(const StreamTotals& t) override { return to.begin(t); }
  bool prepare(const DecodedPart& p) override { return to.prepare(p); }
  bool part(const DecodedPart& p) override {
    if (!to.part(p)) return false;
    ++parts;
    return true;
  }
};

// A section's id and size from the front of `bytes`: nullopt while they have not all arrived.
struct SectionHead {
  uint8_t id = 0;
  uint64_t size = 0;
  size_t head_bytes = 0;  // the id and the varint
};
enum class Parsed { kYes, kNeedMore, kBad };
Parsed read_section_head(std::span<const uint8_t> bytes, SectionHead& h) {
  if (bytes.empty()) return Parsed::kNeedMore;
  core::ByteReader r(bytes.subspan(1));
  h.id = bytes[0];
  h.size = r.varint();
  if (!r.ok()) return bytes.size() - 1 < 10 ? Parsed::kNeedMore : Parsed::kBad;
  h.head_bytes = bytes.size() - r.remaining();
  return Parsed::kYes;
}

const char* kNeedsWhole =
    "this stream's mesh needs the whole of it (a repair or split section, or attributes, metadata or colours): "
    "decode() it";

}  // namespace

struct StreamDecoder::State {
  CountingSink sink;
  DecodeOptions options;
  std::optional<Status> error;
  bool finished = false;
  // Until the mode is known, and in whole mode: every byte so far (header included). In
  // parts mode: the payload bytes not yet consumed.
  std::vector<uint8_t> buffer;
  std::optional<ContainerHeader> header;
  enum class Mode { kUnknown, kParts, kWhole } mode = Mode::kUnknown;
  uint64_t payload_seen = 0;  // payload bytes received
  uint32_t crc = 0;           // of the payload received (parts mode)
  std::vector<uint8_t> parts_section;
  std::optional<chunks::PartStream> parts;
  size_t pending_connectivity = SIZE_MAX;  // parts mode: offset in buffer of a part's first half
  std::vector<std::vector<uint8_t>> waiting;  // parts mode: the added parts' two sections each

  State(PartSink& s, const DecodeOptions& o) : sink(s), options(o) {}
  std::optional<Status> fail(Status s) {
    error = std::move(s);
    return error;
  }
  std::optional<Status> take(std::span<const uint8_t> bytes);
  std::optional<Status> take_sections();
  std::optional<Status> decode_waiting() {
    auto e = parts->decode_pending(options.threads);
    waiting.clear();
    if (e) return fail(*e);
    return std::nullopt;
  }
};

StreamDecoder::StreamDecoder(PartSink& sink, const DecodeOptions& options)
    : state_(std::make_unique<State>(sink, options)) {}
StreamDecoder::~StreamDecoder() = default;

uint32_t StreamDecoder::parts_done() const { return state_->sink.parts; }
uint32_t StreamDecoder::part_count() const { return state_->parts ? state_->parts->part_count() : 0; }

std::optional<Status> StreamDecoder::feed(std::span<const uint8_t> bytes) {
  State& s = *state_;
  if (s.error) return s.error;
  if (s.finished) return s.fail(make_error(Error::kInvalidArgument, "feed() after finish()"));
  return s.take(bytes);
}

std::optional<Status> StreamDecoder::State::take(std::span<const uint8_t> bytes) {
  if (!header) {
    // The header first: its magic is checked as soon as it is here.
    const size_t need = kHeaderSize - buffer.size();
    const size_t now = std::min(need, bytes.size());
    buffer.insert(buffer.end(), bytes.begin(), bytes.begin() + long(now));
    bytes = bytes.subspan(now);
    if (buffer.size() >= 4 || buffer.size() == kHeaderSize) {
      auto h = read_header(buffer);
      if (!h.ok() && h.status().code != Error::kTruncated) return fail(h.status());
      if (h.ok()) header = h.value();
    }
    if (!header) return std::nullopt;
  }
  if (bytes.size() > header->payload_size - payload_seen)
    return fail(make_error(Error::kCorrupt, "trailing bytes after the payload"));
  payload_seen += bytes.size();
  if (mode == Mode::kUnknown && !bytes.empty()) {
    // A polygon stream whose first section is the parts section decodes as it arrives.
    const bool in_parts = header->kind == StreamKind::kPolygon && bytes[0] == uint8_t(SectionId::kParts);
    if (in_parts && header->minor < 5) return fail(make_error(Error::kCorrupt, "a stream in parts needs minor version 5"));
    mode = in_parts ? Mode::kParts : Mode::kWhole;
    if (in_parts) buffer.clear();
  }
  if (mode != Mode::kParts) {
    buffer.insert(buffer.end(), bytes.begin(), bytes.end());
    return std::nullopt;
  }
  crc = core::crc32(bytes, crc);
  buffer.insert(buffer.end(), bytes.begin(), bytes.end());
  return take_sections();
}

// Parts mode: every complete section in the buffer, in order; the parts whose two sections
// are here decoded at once, their bytes then dropped.
std::optional<Status> StreamDecoder::State::take_sections() {
  size_t scan = 0, consumed = 0;
  const uint64_t payload_left_after_buffer = header->payload_size - payload_seen;
  if (pending_connectivity != SIZE_MAX) {  // its section is here whole: go on after it
    SectionHead c;
    read_section_head(std::span<const uint8_t>(buffer).subspan(pending_connectivity), c);
    scan = pending_connectivity + c.head_bytes + size_t(c.size);
  }
  for (;;) {
    SectionHead h;
    const std::span<const uint8_t> rest(buffer.data() + scan, buffer.size() - scan);
    const Parsed got = read_section_head(rest, h);
    if (got == Parsed::kBad) return fail(make_error(Error::kCorrupt, "bad section size"));
    if (got == Parsed::kNeedMore) break;
    if (h.size > rest.size() - h.head_bytes + payload_left_after_buffer)
      return fail(make_error(Error::kCorrupt, "bad section size"));
    if (h.size > rest.size() - h.head_bytes) break;  // not all here yet
    const std::span<const uint8_t> body = rest.subspan(h.head_bytes, size_t(h.size));
    const size_t end = scan + h.head_bytes + size_t(h.size);
    if (!parts) {
      // The first section is the parts section (the mode says so): kept for the whole decode.
      parts_section.assign(body.begin(), body.end());
      auto p = chunks::PartStream::open(parts_section, sink, header->payload_size);
      if (!p.ok()) return fail(p.status());
      parts.emplace(std::move(p).value());
      scan = consumed = end;
      continue;
    }
    if (is_known_optional(h.id) || h.id == uint8_t(SectionId::kRepair) || h.id == uint8_t(SectionId::kSplits))
      return fail(make_error(Error::kInvalidArgument, kNeedsWhole));
    if (h.id >= 128) {  // an optional section of a later minor version: skipped
      scan = end;
      if (pending_connectivity == SIZE_MAX) consumed = end;
      continue;
    }
    const std::string part = std::to_string(parts->parts_added() + 1);
    if (pending_connectivity == SIZE_MAX) {
      if (parts->parts_added() == parts->part_count())
        return fail(make_error(Error::kCorrupt, "the part count does not match the sections"));
      if (h.id != uint8_t(SectionId::kConnectivity))
        return fail(make_error(Error::kCorrupt, "expected a connectivity and a geometry section for part " + part));
      pending_connectivity = scan;
      scan = end;
      continue;
    }
    if (h.id != uint8_t(SectionId::kGeometry))
      return fail(make_error(Error::kCorrupt, "expected a connectivity and a geometry section for part " + part));
    SectionHead c;
    read_section_head(std::span<const uint8_t>(buffer).subspan(pending_connectivity), c);
    // Both sections copied out (the buffer moves as bytes arrive), connectivity then geometry.
    const size_t at = pending_connectivity + c.head_bytes;
    std::vector<uint8_t>& both = waiting.emplace_back(buffer.begin() + long(at), buffer.begin() + long(at + c.size));
    both.insert(both.end(), body.begin(), body.end());
    if (auto e = parts->add(std::span<const uint8_t>(both).first(size_t(c.size)), std::span<const uint8_t>(both).subspan(size_t(c.size))))
      return fail(*e);
    pending_connectivity = SIZE_MAX;
    scan = consumed = end;
  }
  // A part per thread at once (the threads would idle on one); the rest at finish().
  if (waiting.size() >= core::thread_count(options.threads))
    if (auto e = decode_waiting()) return e;
  // Drop what is decoded; a part's first half waiting for its second moves with the rest.
  if (pending_connectivity != SIZE_MAX) pending_connectivity -= consumed;
  buffer.erase(buffer.begin(), buffer.begin() + long(consumed));
  return std::nullopt;
}

std::optional<Status> StreamDecoder::finish() {
  State& s = *state_;
  if (s.error) return s.error;
  if (s.finished) return s.fail(make_error(Error::kInvalidArgument, "finish() called twice"));
  s.finished = true;
  if (!s.header) {
    auto h = read_header(s.buffer);
    return s.fail(h.ok() ? make_error(Error::kTruncated, "header truncated") : h.status());
  }
  if (s.payload_seen < s.header->payload_size)
    return s.fail(make_error(Error::kTruncated, "file truncated: payload of " + std::to_string(s.header->payload_size) +
                                                    " bytes declared, " + std::to_string(s.payload_seen) + " present"));
  if (s.mode != State::Mode::kParts) {
    if (auto e = decode_parts(s.buffer, s.sink, s.options)) return s.fail(*e);
    std::vector<uint8_t>().swap(s.buffer);
    return std::nullopt;
  }
  if (s.pending_connectivity != SIZE_MAX)
    return s.fail(make_error(Error::kCorrupt, "the part count does not match the sections"));
  if (!s.buffer.empty() || !s.parts) return s.fail(make_error(Error::kCorrupt, "bad section size"));
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  if (s.crc != s.header->crc) return s.fail(make_error(Error::kChecksumMismatch, "checksum mismatch: the file is corrupted"));
#endif
  if (!s.waiting.empty())
    if (auto e = s.decode_waiting()) return e;
  if (auto e = s.parts->finish()) return s.fail(*e);
  return std::nullopt;
}

}  // namespace quadzip
