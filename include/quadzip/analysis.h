// Research helpers beside the codec: the topology report of any polygon mesh (`quadzip info`),
// the thesis's polygon-to-quad conversion (4.1.1, `quadzip quadify`) and the thesis's ASCII
// files of a stream (4.7.1, `quadzip export-thesis`).
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "quadzip/types.h"

namespace quadzip {

// The thesis's ASCII view of a stream (section 4.7.1): opcode tokens (Q1..Q13, HOLE records),
// and one handle record per line. Used by `quadzip export-thesis`.
struct ThesisFiles {
  std::string codes;
  std::string handles;
};
Result<ThesisFiles> thesis_files(const Mesh& mesh);

// Topology report of any polygon mesh (no codec restrictions). Definitions in docs/ALGORITHM.md.
struct TopologyReport {
  size_t vertices = 0;
  size_t referenced_vertices = 0;
  size_t faces = 0;
  size_t edges = 0;
  std::vector<std::pair<uint32_t, size_t>> degree_histogram;  // (degree, count), ascending
  size_t components = 0;       // faces connected through shared vertices
  size_t boundary_loops = 0;   // connected pieces of the graph of one-face edges
  long long euler_characteristic = 0;  // V_referenced - E + F
  double genus = 0;            // sum over components of (2 - chi - b) / 2
  std::vector<double> component_genus;  // per component, in order of first face
  size_t non_manifold_edges = 0;      // edges with more than two faces
  size_t non_manifold_vertices = 0;   // vertices whose corners form several fans
  size_t inconsistent_edges = 0;      // two-face edges traversed twice the same way
  size_t degenerate_faces = 0;        // faces repeating a vertex
  size_t bad_indices = 0;             // corners that reference no vertex
  bool codec_ready = false;           // a clean manifold: encode() takes it directly (else, if the
                                      // indices are valid, as manifold pieces + edits)
  std::string codec_problem;          // why not, naming the first offending element
};
TopologyReport analyze(const Mesh& mesh);

// The thesis's polygon-to-quad conversion (4.1.1): each face's centre joined to its edge
// midpoints, giving V + E + F vertices (originals first, then edge midpoints in order of first
// use, then face centres) and sum(deg) quads oriented like their faces.
Result<Mesh> quadify(const Mesh& mesh);

}  // namespace quadzip
