// The decoder's last safety net: is the decoded mesh an oriented 2-manifold with one
// corner fan per vertex? Forged streams that pass every structural check of a decoder could
// still describe a multi-edge or two surfaces touching at a vertex; this rejects them.
#pragma once

#include <optional>
#include <span>
#include <utility>
#include <string>

#include "geometry/topology.h"

namespace quadzip::geom {

// nullopt if every face has distinct vertices, no directed edge occurs twice, and the
// corners around each vertex form a single fan (a cycle, or one path at a border).
std::optional<std::string> check_manifold(const Topology& t);

// The same verdict for the forward decoder's output (formats 2 and later), whose own checks
// already give distinct face vertices and one fan per vertex: only the listed vertex pairs can
// carry a repeated edge, and each is checked in both directions.
std::optional<std::string> check_edges(const Topology& t, std::span<const std::pair<uint32_t, uint32_t>> pairs);

}  // namespace quadzip::geom
