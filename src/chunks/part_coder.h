// One part of a chunked stream, coded on its own (docs/ALGORITHM.md, "Parts"), and the parts
// put together in order into the stream's sections: what the encoder of a whole mesh cut into
// regions (chunked_encoder.h) and the one fed part by part (quadzip::PartEncoder) share.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "chunks/stitch.h"
#include "quadzip/quadzip.h"
#include "stream/polygon_encoder.h"

namespace quadzip::chunks {

inline constexpr uint32_t kNoLocal = 0xffffffffu;

// One part as the polygon coder takes it: its own vertices (the ones it owns first, then
// copies), and per local vertex the input vertex it is.
struct PartMesh {
  Mesh mesh;
  std::vector<uint32_t> input;  // local vertex -> input vertex
  uint32_t owned = 0;           // local vertices below this are owned, the rest are copies
};

// Splits every local vertex whose faces form several fans (the part's border pinches there)
// into one vertex per fan: the codec takes manifold parts only. The extra fans get new local
// vertices, copies of the same input vertex.
void split_fans(PartMesh& part);

// A part from its faces: face(i) for i < count gives face i's input vertex ids; owns(v) says
// whether this part owns input vertex v (the first part with a face on it does); isolated:
// vertices no face uses, owned here too (the last part takes them). local_of: the caller's
// scratch, input vertex -> local id, all kNoLocal before and after.
template <class FaceAt, class Owns>
PartMesh build_part(size_t count, FaceAt&& face, Owns&& owns, std::span<const float> positions,
                    std::span<const uint32_t> isolated, std::vector<uint32_t>& local_of) {
  PartMesh part;
  auto add = [&](uint32_t v) {
    local_of[v] = uint32_t(part.input.size());
    part.input.push_back(v);
  };
  for (size_t i = 0; i < count; ++i)
    for (uint32_t v : face(i))
      if (local_of[v] == kNoLocal && owns(v)) add(v);
  for (uint32_t v : isolated) add(v);
  part.owned = uint32_t(part.input.size());
  Mesh& m = part.mesh;
  m.face_offsets.reserve(count + 1);
  m.face_offsets.push_back(0);
  for (size_t i = 0; i < count; ++i) {
    for (uint32_t v : face(i)) {
      if (local_of[v] == kNoLocal) add(v);
      m.face_indices.push_back(local_of[v]);
    }
    m.face_offsets.push_back(uint32_t(m.face_indices.size()));
  }
  for (uint32_t v : part.input) local_of[v] = kNoLocal;  // the scratch is clean for the next part
  m.positions.resize(3 * part.input.size());
  for (size_t i = 0; i < part.input.size(); ++i)
    for (int k = 0; k < 3; ++k) m.positions[3 * i + k] = positions[3 * size_t{part.input[i]} + k];
  split_fans(part);
  return part;
}

struct CodedPart {
  std::optional<Status> error;
  stream::PolygonCode code;
  std::vector<uint32_t> input;  // local vertex -> input vertex
  uint32_t owned = 0;
};

// What every part of one stream shares: the whole mesh's quantization grid (so that a copy and
// its vertex agree) and residual coding; droppable: per input vertex, or empty (params.droppable).
struct PartRules {
  const EncodeOptions& options;
  const stream::PolygonParams& params;
  const geom::GridBox& box;
  geom::TableUse tables;
};

// Codes one part: the error is set where the polygon coder refuses it.
CodedPart code_part(PartMesh part, const PartRules& rules);

// The parts put together in order: global vertex ids (each part's owned vertices in its
// decoded order), the copies' targets, the sections. face_id(p, f): the input face that part
// p's face f is (for the face order; null: no orders kept, as for a mesh fed part by part).
class PartAssembler {
 public:
  PartAssembler(uint64_t vertex_count, bool want_orders, bool want_positions);
  void add(CodedPart& part, uint32_t first_input_face, std::span<const uint32_t> input_faces);
  // The stream's sections (parts section first), sizes, orders and choices.
  stream::PolygonCode finish();
  uint32_t parts() const { return uint32_t(stitch_.copies.size()); }

 private:
  bool want_orders_, want_positions_;
  std::vector<uint32_t> global_;
  uint32_t next_global_ = 0;
  Stitch stitch_;
  stream::PolygonCode code_;
  std::vector<stream::OwnedSection> part_sections_;
  bool first_ = true;
};

}  // namespace quadzip::chunks
