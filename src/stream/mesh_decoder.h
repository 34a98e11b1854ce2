// Decodes a parsed stream into its mesh: connectivity, the decoder's manifold check, geometry,
// the repair edits and the optional sections. decode() returns the mesh; inspect() the facts
// gathered on the way (DecodeFacts), so that a stream is decoded once either way.
#pragma once

#include "connectivity/connectivity_code.h"
#include "connectivity/forward_codec.h"
#include "geometry/geometry_codec.h"
#include "planar/planar_codec.h"
#include "quadzip/types.h"
#include "repair/make_manifold.h"
#include "stream/layout.h"

namespace quadzip::stream {

struct DecodeFacts {
  conn::ForwardCost cost;          // kPolygon: the connectivity's cost split (sum of -log2 p; summed over parts)
  conn::ConnectivityCode thesis;   // kThesis: the records as read
  geom::GeometryChoice geometry;   // kPolygon (in parts: the first part's, the largest error, tables and plane residuals if any)
  planar::PlanarReport planar;     // kDelaunay2D
  repair::Edits edits;             // a repaired stream's edits
  uint64_t split_copies = 0;       // a welded stream's vertex copies (split section)
};

// facts may be null. threads: for a stream in parts (0: one per core).
Result<Mesh> decode_layout(const StreamLayout& layout, DecodeFacts* facts, unsigned threads = 1);

// A polygon stream's (or part's) connectivity, check, geometry and repair edits, without the
// optional sections.
Result<Mesh> decode_polygon_mesh(const StreamLayout& layout, DecodeFacts* facts);

}  // namespace quadzip::stream
