// The public header's plain functions: the version, error names, Mesh::add_face.
#include "quadzip/quadzip.h"

namespace quadzip {

const char* version() { return QUADZIP_VERSION_STRING; }
uint32_t version_number() { return QUADZIP_VERSION_NUMBER; }

const char* error_name(Error e) {
  switch (e) {
    case Error::kInvalidArgument: return "invalid-argument";
    case Error::kNotQuad: return "not-quad";
    case Error::kDegenerateFace: return "degenerate-face";
    case Error::kBadIndex: return "bad-index";
    case Error::kNonManifoldEdge: return "non-manifold-edge";
    case Error::kInconsistentOrientation: return "inconsistent-orientation";
    case Error::kNonManifoldVertex: return "non-manifold-vertex";
    case Error::kTooLarge: return "too-large";
    case Error::kBadMagic: return "bad-magic";
    case Error::kUnsupportedVersion: return "unsupported-version";
    case Error::kTruncated: return "truncated";
    case Error::kChecksumMismatch: return "checksum-mismatch";
    case Error::kCorrupt: return "corrupt";
    case Error::kNotPlanar: return "not-planar";
  }
  return "unknown";
}

void Mesh::add_face(std::span<const uint32_t> corners) {
  if (face_offsets.empty()) face_offsets.push_back(0);
  face_indices.insert(face_indices.end(), corners.begin(), corners.end());
  face_offsets.push_back(static_cast<uint32_t>(face_indices.size()));
}

}  // namespace quadzip
