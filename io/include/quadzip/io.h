// quadzip's file formats (target quadzip::io): OBJ and PLY reading and writing, whole files,
// atomic output, the round-trip check, and JSON for tools. Built on the public codec API only.
#pragma once

#include "quadzip/io/compare.h"
#include "quadzip/io/json.h"
#include "quadzip/io/files.h"
#include "quadzip/io/mesh_file.h"
#include "quadzip/io/obj.h"
#include "quadzip/io/ply.h"
