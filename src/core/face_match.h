// Whether one face repeats another: the same corners from another start, either way round.
// Double-sided models repeat every face turned; soups repeat faces as they are. The repair
// pieces (repair/make_manifold.cpp), the face list (connectivity/face_list.cpp) and the
// encoder's repeat edits (encode.cpp) all ask it, so it is answered once, here.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace quadzip::core {

struct FaceMatch {
  uint32_t rotation = 0;  // a[j] == b[(rotation + j) % d], or b[(rotation - j) % d] if turned
  bool turned = false;
};

// How face a repeats face b read from corner b_start (b[(b_start + k) % d] is its corner k), if
// it does: unturned before turned, the smallest rotation first (a face that repeats a vertex
// may match several ways; the face list's stream depends on this order).
inline std::optional<FaceMatch> match_face(std::span<const uint32_t> a, std::span<const uint32_t> b,
                                           uint32_t b_start = 0) {
  const size_t d = a.size();
  if (b.size() != d || d == 0) return std::nullopt;
  for (int turned = 0; turned < 2; ++turned)
    for (size_t rot = 0; rot < d; ++rot) {
      bool same = true;
      for (size_t j = 0; j < d && same; ++j)
        same = a[j] == b[(b_start + (turned ? rot + d - j : rot + j)) % d];
      if (same) return FaceMatch{uint32_t(rot), turned != 0};
    }
  return std::nullopt;
}

// A hash of a face's corner set (sorted, so equal for every rotation and turn): candidates
// for match_face. `scratch` is reused between calls.
inline uint64_t corner_set_hash(std::span<const uint32_t> corners, std::vector<uint32_t>& scratch) {
  scratch.assign(corners.begin(), corners.end());
  std::sort(scratch.begin(), scratch.end());
  uint64_t h = scratch.size();
  for (uint32_t v : scratch) h = (h ^ v) * 0x100000001b3ull;
  return h;
}

}  // namespace quadzip::core
