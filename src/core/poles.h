// Poles: vertices with many corners (a CAD disc's centre, a cone's apex, one face repeated
// many times). Every per-vertex search of the codec scans a vertex's few corners or edges
// linearly, which is quadratic at a pole (a fan of 200,000 triangles took seconds, a forged
// stream of repeats minutes to decode); beyond this many entries, a vertex's list is sorted
// and searched by halves instead. One bound for all of them: the scans are equally cheap.
#pragma once

#include <cstddef>

namespace quadzip::core {

inline constexpr size_t kPoleEntries = 16;

}  // namespace quadzip::core
