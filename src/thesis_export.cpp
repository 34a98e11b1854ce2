// thesis_files(): the thesis's ASCII view of a stream (section 4.7.1), for `quadzip export-thesis`.
#include <string>

#include "connectivity/edge_table.h"
#include "connectivity/thesis_encoder.h"
#include "connectivity/opcodes.h"
#include "core/status.h"
#include "quadzip/analysis.h"
#include "quadzip/quadzip.h"

namespace quadzip {

Result<ThesisFiles> thesis_files(const Mesh& mesh) {
  QZ_TRY_ASSIGN(table, conn::build_edge_table(mesh));
  if (table.polygon_count()) {
    const uint32_t f = table.input_face(conn::FaceId(table.quad_count()));
    Status s = make_error(Error::kNotQuad, "face " + std::to_string(f + 1) +
                                               " is not a quad; the thesis's files describe quad meshes");
    s.face = f;
    return s;
  }
  const conn::ConnectivityCode code = conn::encode_thesis_connectivity(table, nullptr);
  ThesisFiles out;
  size_t hole = 0, bit = 0;
  for (size_t i = 0; i < code.ops.size(); ++i) {
    if (i) out.codes += (i % 16 == 0) ? '\n' : ' ';
    const uint8_t op = code.ops[i];
    if (op != conn::kOpHole) {
      out.codes += 'Q';
      out.codes += std::to_string(op);
      continue;
    }
    const uint32_t k = code.hole_degrees[hole++];
    out.codes += "HOLE:" + std::to_string(k) + ":";
    for (uint32_t j = 0; j + 2 < k; ++j) out.codes += char('0' + code.hole_bits[bit++]);
    out.codes += ':';
    for (uint32_t j = 1; j < k; ++j) out.codes += char('0' + code.hole_bits[bit++]);
  }
  if (!out.codes.empty()) out.codes += '\n';
  for (const conn::HandleRecord& h : code.handles)
    out.handles += std::to_string(h.face) + " " + std::to_string(h.local) + " " +
                   std::to_string(h.gate_face) + " " + std::to_string(h.gate_local) + "\n";
  return out;
}

}  // namespace quadzip
