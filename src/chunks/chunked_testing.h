// For tests only: keep a mesh's parts even where coding it whole is smaller (code_mesh() codes
// very compressible meshes whole too, and keeps the smaller), so that small test meshes with
// small parts exercise the parts path in every mode.
#pragma once

namespace quadzip::chunks {

void keep_parts_for_testing(bool keep);

}  // namespace quadzip::chunks
