// quadzip's base types: errors (Error, Status, Result) and the polygon Mesh with its optional
// attributes and tags. Everything that handles meshes or errors includes this; the codec's own
// interface is quadzip/quadzip.h, which re-exports it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace quadzip {

// ---- errors --------------------------------------------------------------------------------

enum class Error : uint8_t {
  kInvalidArgument = 1,   // options out of range
  kNotQuad,               // a face has a degree the codec cannot take yet
  kDegenerateFace,        // a face repeats a vertex
  kBadIndex,              // a face references a vertex that does not exist
  kNonManifoldEdge,       // an edge has more than two faces
  kInconsistentOrientation,  // two faces traverse an edge in the same direction
  kNonManifoldVertex,     // a vertex's corners form more than one fan
  kTooLarge,              // counts beyond what the format can hold
  kBadMagic,              // not a .qz stream
  kUnsupportedVersion,    // a major version this build cannot read
  kTruncated,             // the stream ends early
  kChecksumMismatch,      // the payload CRC does not match
  kCorrupt,               // the stream is structurally invalid
  kNotPlanar,             // delaunay2d: not a valid planar (x,y) triangulation
};

// A short, stable name for an error code, e.g. "checksum-mismatch".
const char* error_name(Error e);

// An error code plus a human-readable message naming the offending element. Fields, not text,
// carry what a tool needs: the face (to name its file line) and the advice, apart from the
// message, so that a message can be quoted without it (as EncodeReport::repair_reason is).
struct Status {
  Error code;
  std::string message;
  int64_t face = -1;  // 0-based index of the offending input face, if any (tools map it to a line)
  std::string hint = {};  // what to do about it, if the library can say (e.g. "re-orient the faces consistently")
};

// Either a value or a Status. Deliberately small: ok(), value(), status().
template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}              // NOLINT: implicit by design
  Result(Status status) : v_(std::move(status)) {}       // NOLINT
  bool ok() const { return v_.index() == 0; }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const Status& status() const { return std::get<1>(v_); }

 private:
  std::variant<T, Status> v_;
};

// ---- meshes --------------------------------------------------------------------------------

// What OBJ says about a run of faces: the object (`o`), group (`g`, all its names), material
// (`usemtl`) and smoothing group (`s`, with `0` read as `off`) in effect; empty if none.
struct FaceTag {
  std::string object, group, material, smoothing;
  friend bool operator==(const FaceTag&, const FaceTag&) = default;
};

// A polygon mesh. Face f has corners face_indices[face_offsets[f] .. face_offsets[f+1]).
// face_offsets is empty or has face_count()+1 entries starting at 0.
struct Mesh {
  std::vector<float> positions;        // x, y, z per vertex
  std::vector<uint32_t> face_indices;  // vertex index per corner
  std::vector<uint32_t> face_offsets;  // prefix sums of face degrees
  // Optional per-corner attributes, as OBJ's `vt` and `vn`: a table of values and, for every
  // corner (parallel to face_indices), an index into it or kNoAttribute. An empty index array
  // means the mesh has none. A vertex on a seam has several texture coordinates this way.
  std::vector<float> texcoords;            // u, v per entry
  std::vector<uint32_t> texcoord_indices;  // per corner, or empty
  std::vector<float> normals;              // x, y, z per entry
  std::vector<uint32_t> normal_indices;    // per corner, or empty
  // Optional OBJ metadata: the `mtllib` lines, and per face an index into face_tags (or an
  // empty face_tag_indices: the mesh has no tags).
  std::vector<std::string> material_libraries;
  std::vector<FaceTag> face_tags;
  std::vector<uint32_t> face_tag_indices;
  // Optional vertex colours, r, g, b per vertex as the file has them (PLY red/green/blue,
  // usually bytes 0..255; OBJ `v x y z r g b`, usually 0..1), or empty.
  std::vector<float> colors;

  size_t vertex_count() const { return positions.size() / 3; }
  size_t face_count() const { return face_offsets.empty() ? 0 : face_offsets.size() - 1; }
  uint32_t face_degree(size_t f) const { return face_offsets[f + 1] - face_offsets[f]; }
  std::span<const uint32_t> face(size_t f) const {
    return {face_indices.data() + face_offsets[f], face_degree(f)};
  }
  // Appends a face; keeps face_offsets consistent.
  void add_face(std::span<const uint32_t> corners);
};

inline constexpr uint32_t kNoAttribute = 0xffffffffu;

}  // namespace quadzip
