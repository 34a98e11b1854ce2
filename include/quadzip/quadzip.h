// quadzip: lossless compression of quad-dominant polygon meshes.
//
// The codec's public API (the base types are in quadzip/types.h, included here; the research
// helpers analyze(), quadify() and thesis_files() in quadzip/analysis.h). A Mesh is a plain polygon soup (positions + face corner lists); encode()
// turns it into a self-describing .qz byte stream and decode() turns it back. decode() is
// safe on untrusted input: a truncated, corrupted or forged stream yields an Error, never a
// crash, a hang or an allocation larger than a small multiple of the input size.
//
// Vertex renumbering: the decoder emits vertices in the codec's conquest order and faces in
// conquest order, each rotated to start at its gate corner (Method::kDelaunay2D: border loops,
// interior vertices in Hilbert order, unused vertices; triangles in the decoder's order).
// EncodeReport::vertex_order and face_order say exactly how the decoded mesh maps back.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "quadzip/types.h"
#include "quadzip/version.h"

namespace quadzip {

// The linked library's version: "1.0.0" and QUADZIP_VERSION_NUMBER's value (the macros give
// the headers' version).
const char* version();
uint32_t version_number();

// ---- codec ---------------------------------------------------------------------------------

// Format versions (docs/FORMAT.md). encode() writes kFormatMajor by default (with a repair
// section for messy input coded as manifold pieces + edits), kDelaunay2DFormat for
// Method::kDelaunay2D, and kThesisFormat when asked (EncodeOptions::format); decode() reads
// these three. Majors 2, 3 and 5-12 were development versions and are refused.
inline constexpr uint32_t kFormatMajor = 13;
inline constexpr uint32_t kThesisFormat = 1;
inline constexpr uint32_t kDelaunay2DFormat = 4;
// Minor 1: the optional corner-attribute section (texture coordinates, normals); minor 2: its
// predictors from the decoded positions; minor 3: the optional OBJ metadata section; minor 4:
// the optional vertex colour section; minor 5: streams in parts (EncodeOptions::part_faces);
// minor 6: colours on a decimal lattice (bytes / 255 or n 10^-d, as OBJ text holds them);
// minor 7: position residuals across the local surface plane (scans).
inline constexpr uint32_t kFormatMinor = 7;

// EncodeOptions::part_faces by default: meshes of more than twice this many faces are coded
// in parts that decode independently, at once on several threads.
inline constexpr uint32_t kDefaultPartFaces = 32768;

// How the connectivity is coded. kPolygon: the quad-dominant conquest codec (format 13, or the
// thesis's format 1). kDelaunay2D (format 4): planar or 2.5D triangle meshes by constrained-Delaunay flips
// (thesis chapter 5): x and y on an integer grid, z carried along; see docs/ALGORITHM.md.
enum class Method : uint8_t { kPolygon = 0, kDelaunay2D = 1 };

// How position residuals are coded: static tables written with the file (positions decode
// about twice as fast; a few hundred bytes of tables, and no adaptation) or adaptive models.
enum class ResidualCoding : uint8_t {
  kAuto,      // tables from 65,536 vertices up where they cost at most 1 % more; else adaptive
  kAdaptive,  // adaptive models (the smallest files; slower to decode)
  kTables,    // static tables
};

struct EncodeOptions {
  Method method = Method::kPolygon;
  // kDelaunay2D: if the method's limits are exceeded (positions off a 28-bit grid, flips
  // beyond the format's cap), write the default format instead and say why in
  // EncodeReport::fallback_reason. Invalid planar input is an error either way.
  bool allow_fallback = true;
  // kFormatMajor (the default): forward-decoded, entropy-coded connectivity and predicted,
  // entropy-coded positions (plus a repair section for messy input), residuals as
  // `residual_coding` says. kThesisFormat (1): the thesis-faithful stream (4-bit opcodes,
  // handle records, lazy Wrap&Zip decoding, raw positions), for clean quad meshes only.
  uint32_t format = kFormatMajor;
  ResidualCoding residual_coding = ResidualCoding::kAuto;
  // 0 (default): lossless positions, bit for bit. 1..30 (format 13): uniform quantization
  // on the bounding box with this many bits on its largest side; the error of every
  // coordinate is at most half a step, plus the rounding to float32 (EncodeReport::max_error).
  uint32_t quantization_bits = 0;
  // 0 (default): texture coordinates / normals bit for bit. 1..30: texture coordinates on a
  // grid of that many bits on their bounding box's largest side; normals on the octahedral
  // square (unit length after decoding). EncodeReport::*_max_error gives the deviation.
  uint32_t texcoord_bits = 0, normal_bits = 0;
  // 0 (default): vertex colours bit for bit. 8: colours as bytes: on the unit scale (no value
  // above 1, OBJ's convention) the nearest k / 255 (each moves at most 1/510), else the nearest
  // whole number 0..255 (PLY's bytes); out-of-range values are clamped. EncodeReport::color_max_error.
  uint32_t color_bits = 0;
  // Messy input (non-manifold edges or vertices, inconsistent orientation, faces repeating a
  // vertex): true (default) codes it exactly anyway, as manifold pieces plus the edits that
  // restore it (a repair section); false refuses it,
  // naming the first offending element.
  bool repair = true;
  // Format 12: a mesh of more than 2 * part_faces faces is cut into parts of about part_faces
  // faces, grown over the surface, each coded on its own (a border vertex is owned by one part
  // and a copy in the others): the parts encode and decode in parallel, for 1-2.5 % more bytes
  // (1.2 % on a 1M-quad mesh at 14 bits). 0: never cut. Smaller meshes are coded as one, as without parts.
  // Where parts cost most (a mesh of at most 8 parts of 4,096 faces or more, or under a byte
  // per face) the whole mesh is coded too and kept if the parts would be over 3 % larger (1 %
  // for at most 8 parts).
  uint32_t part_faces = kDefaultPartFaces;
  // Threads coding parts at once (0: one per core). The stream is the same for every count.
  uint32_t threads = 1;
  // For a progress line: called as each part is coded, with the parts coded so far and how many
  // there are, one call at a time, from the coding threads (a mesh coded whole: no calls).
  std::function<void(uint32_t done, uint32_t parts)> on_part;
};

struct DecodeOptions {
  // Threads decoding a stream's parts at once (0: one per core); streams without parts
  // decode on one. The mesh is the same for every count.
  uint32_t threads = 1;
};

// What the encoder did, for tools, tests and attribute remapping.
struct EncodeReport {
  // Decoded vertex i is input vertex vertex_order[i].
  std::vector<uint32_t> vertex_order;
  // Decoded face i is input face face_order[i].first read from its corner .second.
  std::vector<std::pair<uint32_t, uint32_t>> face_order;
  // Decoded texture coordinate / normal entry i is input entry texcoord_order[i] (the tables
  // come back in order of first use, unused entries last).
  std::vector<uint32_t> texcoord_order, normal_order;
  size_t bytes_attributes = 0;    // the corner-attribute section
  size_t bytes_metadata = 0;      // the OBJ metadata section (counted in bytes_container)
  size_t bytes_colors = 0;        // the vertex colour section (counted in bytes_container)
  uint32_t texcoord_bits = 0, normal_bits = 0;  // as asked (0: lossless)
  double texcoord_max_error = 0;  // quantized texture coordinates: largest component deviation
  double normal_max_error = 0;    // quantized normals: largest component deviation of the unit normal
  uint32_t color_bits = 0;        // as asked (0: lossless)
  double color_max_error = 0;     // colours at 8 bits: the largest change of a finite value
  size_t bytes_total = 0;         // = container + connectivity + geometry + attributes
  size_t bytes_container = 0;     // file header (magic, version, size, CRC) and section framing
  size_t bytes_connectivity = 0;  // opcodes, hole and handle records or tokens, roots, counts
  size_t bytes_geometry = 0;
  uint32_t format = 0;           // the format actually written
  uint32_t parts = 0;            // format 13 in parts: how many (0: one mesh)
  uint32_t geometry_mode = 0;    // 0 raw, 1 quantized, 2 float, 3 decimal grid; format 4 also 4: binary grid
  uint32_t decimals = 0;         // decimal-grid mode: digits after the point
  double max_error = 0;          // quantized: the guaranteed bound on each coordinate's error (half a
                                 // step, plus half a float32 ulp of the box's largest coordinate)
  std::string fallback_reason;   // why the format or method asked for was not possible
  uint64_t flips = 0;            // format 4: Lawson flips coded
  uint32_t rounds = 0;           // format 4: flip rounds
  bool repaired = false;          // messy input coded as manifold pieces + edits (a repair section)
  // Messy input coded as its faces as they are (a face list: vertex and face order the input's),
  // which was smaller than the pieces and edits; repair_reason says what was messy.
  bool face_list = false;
  // Coded welded (vertices with equal positions as one, a split section restoring them, where
  // that was smaller): how many input vertices are copies of an earlier one's position.
  uint64_t split_copies = 0;
  // Repaired messy input: vertex copies merged back, faces turned back, faces
  // stored as they are (a vertex twice, under three corners), faces cut loose entirely; and
  // the first problem the cuts solved, as the strict codec would have named it.
  uint64_t repair_merges = 0, repair_flips = 0, repair_stored_faces = 0, repair_detached_faces = 0;
  uint64_t repair_repeated_faces = 0;  // faces coded as repeats of decoded ones (double-sided models)
  std::string repair_reason;
  int64_t repair_face = -1;  // the input face repair_reason names (Status::face), or -1
  // Format 12: estimated split of the connectivity bytes (sum of -log2 p of what was coded).
  double bytes_opcodes = 0, bytes_holes = 0, bytes_aux = 0, bytes_headers = 0;
};

// Compresses any polygon mesh (isolated vertices allowed; messy ones as EncodeOptions::repair
// says). Quads are the cheap common case; faces of other degrees need format 13.
// Options out of range are an Error::kInvalidArgument.
Result<std::vector<uint8_t>> encode(const Mesh& mesh, const EncodeOptions& options = {},
                                    EncodeReport* report = nullptr);

// Decompresses a .qz stream. Safe on untrusted input.
Result<Mesh> decode(std::span<const uint8_t> data);
Result<Mesh> decode(std::span<const uint8_t> data, const DecodeOptions& options);

// Header-level facts about a .qz stream, read without decoding the mesh (but with the
// checksum verified).
struct StreamInfo {
  uint32_t format_major = 0;
  uint32_t format_minor = 0;
  uint64_t vertices = 0;
  uint64_t faces = 0;             // all real faces
  uint64_t polygons = 0;          // of which not quads
  uint64_t holes = 0;             // in parts: summed over the parts (their cut borders are holes too)
  uint64_t components = 0;        // in parts: likewise
  uint64_t opcodes = 0;
  uint64_t handles = 0;          // format 1 only: handle records
  uint64_t parts = 0;            // format 13 in parts: how many (0: one mesh)
  uint32_t geometry_mode = 0;    // as in EncodeReport
  Method method = Method::kPolygon;
  uint64_t flips = 0, rounds = 0;  // format 4 (kDelaunay2D); its border loops are in `holes`
  uint32_t quantization_bits = 0, decimals = 0;
  uint32_t mirror_axis = 0;       // mirror copies about x, y or z (1..3), 0 none
  bool residual_tables = false;   // position residuals from static tables
  bool residual_models_shared = false;  // adaptive residual models shared by x, y, z (small meshes)
  bool traversal_order = false;   // a triangle mesh's positions in traversal order (FORMAT.md 6.7)
  bool residual_plane = false;    // residuals across the local surface plane (FORMAT.md 6.8, minor 7)
  size_t bytes_total = 0;         // = container + connectivity + geometry + attributes
  size_t bytes_container = 0;
  size_t bytes_connectivity = 0;
  size_t bytes_geometry = 0;
  size_t bytes_attributes = 0;    // corner attributes (minor version 1)
  uint64_t texcoords = 0, normals = 0;  // attribute table sizes
  size_t bytes_texcoords = 0, bytes_normals = 0;  // their coded bytes within bytes_attributes
  // How each table is coded, in words ("lossless on a decimal grid of 6 digits, from the
  // surface, value repeats"; empty without the table).
  std::string texcoord_coding, normal_coding;
  size_t bytes_metadata = 0;      // OBJ metadata (minor version 3), counted in bytes_container
  uint64_t face_tags = 0, material_libraries = 0;
  bool repaired = false;          // a repair section restores messy input
  bool face_list = false;         // the faces are a face list (messy input whose pieces would cost more)
  uint64_t split_copies = 0;      // coded welded: vertex copies the split section restores
  uint64_t repair_merges = 0, repair_flips = 0, repair_stored_faces = 0;  // if repaired
  uint64_t repair_repeated_faces = 0;
  size_t bytes_colors = 0;        // vertex colours (minor versions 4 and 6), counted in bytes_container
  bool colors = false;
  std::string color_coding;       // "bytes", "floats", "bytes / 255, 6 decimals", "decimal grid, 4 decimals"
  // Split of bytes_connectivity: opcodes, HOLE records, aux tokens (format 13: pins and
  // targets) or handle records (format 1), and headers (counts and component roots).
  // Format 12 values are the decoder's sum of -log2 p, so they add up to the coded size
  // within the range coder's few bytes of flush, which are counted with the headers.
  double bytes_opcodes = 0, bytes_holes = 0, bytes_aux = 0, bytes_headers = 0;
};
Result<StreamInfo> inspect(std::span<const uint8_t> data);

// decode() and inspect() from one decoding: the mesh, and its stream's facts in *info (left
// untouched on error). A little slower than decode() alone, which skips the cost estimates.
Result<Mesh> decode(std::span<const uint8_t> data, StreamInfo* info, const DecodeOptions& options = {});

// ---- decoding part by part ----------------------------------------------------------------

// A stream's counts, as its headers declare them (decode_parts() checks every part against
// them): what a writer needs before the first part, e.g. a PLY header.
struct StreamTotals {
  uint32_t parts = 1;
  uint64_t vertices = 0, faces = 0, corners = 0;
  // False from a StreamDecoder fed a stream in parts: the counts come with the parts, so
  // vertices, faces and corners are 0 here (a PLY writer, which needs them first, should
  // decode_parts() the whole stream instead).
  bool complete = true;
};

// One decoded part, in the mesh's global terms: its vertices are ids first_vertex onwards,
// its faces first_face onwards, and its corners name vertices of this or earlier parts only.
// The spans are valid during the call.
struct DecodedPart {
  uint32_t index = 0, count = 1;        // part `index` of `count`
  uint64_t first_vertex = 0, first_face = 0, first_corner = 0;
  std::span<const float> positions;        // 3 per vertex
  std::span<const uint32_t> face_offsets;  // faces + 1 entries, from 0 (empty: no faces)
  std::span<const uint32_t> corners;       // global vertex ids
};

class PartSink {
 public:
  virtual ~PartSink() = default;
  // Called once, before any part; false stops the decoding (an Error).
  virtual bool begin(const StreamTotals& totals) = 0;
  // Optional: called for every part on the thread that decoded it, as soon as it is decoded:
  // in any order and at the same time as other parts' prepare() and part() calls. A sink does
  // its per-part work here (format the part's bytes, write them at a fixed offset) so that it
  // runs on all the decoding threads; part() then only has to put things in order. False
  // stops the decoding (an Error).
  virtual bool prepare(const DecodedPart&) { return true; }
  // Called for every part in order, from one thread at a time (not always the caller's), after
  // its prepare(); false stops the decoding (an Error).
  virtual bool part(const DecodedPart& part) = 0;
};

// Decodes positions and faces part by part (docs/FORMAT.md 13), in order, on
// options.threads threads, without holding the whole mesh: a writer can put each part in its
// file and drop it, so that memory stays a few parts deep. A stream without parts is one part.
// Streams whose mesh needs the whole of it (a repair section; texture coordinates, normals,
// OBJ metadata or colours) are refused with kInvalidArgument: decode() them. Safe on untrusted
// input: an Error may come after some parts were handed out.
std::optional<Status> decode_parts(std::span<const uint8_t> data, PartSink& sink, const DecodeOptions& options = {});
// True if decode_parts() takes the stream: its layout is read, not its checksum (the decode
// verifies that) nor its contents.
bool decodes_in_parts(std::span<const uint8_t> data);

// decode_parts() while the bytes are still arriving (a download, a pipe): feed() them in
// pieces of any size, and each part goes to the sink as soon as its sections are complete
// (with options.threads = N > 1, as soon as N parts are: they decode at once, the last ones
// at finish()); finish() after the last byte.
// A stream not in parts goes to the sink as one part at finish(). The container's checksum
// covers the whole payload, so it is checked at finish(): the parts handed out before it were
// each checked as decode_parts() checks them, and a stream that fails later (a bad checksum,
// a truncation, a repair section or attributes, which need the whole mesh) is an Error from
// feed() or finish() after them. After an Error every call returns it again.
class StreamDecoder {
 public:
  explicit StreamDecoder(PartSink& sink, const DecodeOptions& options = {});
  ~StreamDecoder();
  StreamDecoder(const StreamDecoder&) = delete;
  StreamDecoder& operator=(const StreamDecoder&) = delete;
  std::optional<Status> feed(std::span<const uint8_t> bytes);
  std::optional<Status> finish();
  // Parts handed to the sink so far, and the stream's part count (0 until its parts section).
  uint32_t parts_done() const;
  uint32_t part_count() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Encoding a mesh fed part by part, for one too large to hold twice (a binary PLY whose faces
// already come in compact runs, as `quadzip decompress` writes them): every position first,
// then the faces a part at a time, each naming vertices by their index in `positions`. Memory
// is the positions, 8 bytes a vertex more (4 more per thread), the coded bytes and the parts
// not yet coded: not the mesh's face arrays nor encode()'s working copies. The stream is format 13 in parts, as encode() writes
// for a large mesh, with the caller's parts (one part owns a vertex: the first to use it;
// vertices no face uses go to the last part); the same bytes for every thread count. Parts
// are coded on options.threads threads while the caller adds more, at most two per thread
// waiting (options.on_part is called as each is put in the stream, one call at a time from
// any of those threads, with 0 for the count, not known ahead); an error is the first in the
// parts' order, returned by add() or finish(). Positions only (no attributes, colours or
// metadata) and the polygon method; repeated positions stay separate vertices. A part the
// strict coder refuses (messy faces), or a mirror-symmetric mesh (smaller coded whole), is an
// Error naming it: encode() the whole mesh then.
class PartEncoder {
 public:
  // positions: 3 floats per vertex, to outlive the encoder. report_orders: finish()'s report
  // also gives the vertex and face order (12 bytes a vertex and face more).
  explicit PartEncoder(std::span<const float> positions, const EncodeOptions& options = {}, bool report_orders = false);
  ~PartEncoder();
  PartEncoder(const PartEncoder&) = delete;
  PartEncoder& operator=(const PartEncoder&) = delete;
  // One part's faces: face_offsets (faces + 1 entries, from 0) into corners (vertex ids).
  // After an Error every call returns it again.
  std::optional<Status> add(std::span<const uint32_t> face_offsets, std::span<const uint32_t> corners);
  // The stream, after the last part. report: sizes, parts and geometry (and the orders, if asked).
  Result<std::vector<uint8_t>> finish(EncodeReport* report = nullptr);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The geometry coding in words, as `quadzip info` names it ("quantized to 14 bits", "lossless
// decimal grid, 6 decimals", "lossless float32 (predicted)", "raw float32", ...); with details,
// also the mirror axis and residual tables (", mirror copies about x, residual tables").
std::string describe_geometry(const StreamInfo& info, bool details = false);

}  // namespace quadzip
