// quadzip's version. The one place it is written: CMake reads it from here for the package's
// version (find_package(quadzip 1.0)), and quadzip::version() returns the linked library's, so
// a program can tell a header/library mismatch.
//
// 1.0.0 is the version of the library's interface in preparation; the bitstream may change
// until README declares a release (docs/FORMAT.md names the format a build writes).
#pragma once

#define QUADZIP_VERSION_MAJOR 1
#define QUADZIP_VERSION_MINOR 0
#define QUADZIP_VERSION_PATCH 0
#define QUADZIP_VERSION_STRING "1.0.0"
// MAJOR * 10000 + MINOR * 100 + PATCH, for #if comparisons.
#define QUADZIP_VERSION_NUMBER \
  (QUADZIP_VERSION_MAJOR * 10000 + QUADZIP_VERSION_MINOR * 100 + QUADZIP_VERSION_PATCH)
