// Files: whole-file reading, mesh files told apart by their first line, and atomic output.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quadzip/io/mesh_file.h"

namespace quadzip::io {

// OBJ or PLY text, told apart by its first line; `name` is what errors call it.
Result<MeshFile> parse_mesh(std::string_view text, const std::string& name,
                            const std::function<void(double)>& progress = {});
// The same for a file.
Result<MeshFile> read_mesh(const std::string& path, const std::function<void(double)>& progress = {});

Result<std::vector<uint8_t>> read_file(const std::string& path);

// Writes through a temporary file in the same folder and renames it into place, so a
// failure never leaves a partial output. Refuses to replace an existing file unless `force`.
std::optional<Status> write_file_atomic(const std::string& path, std::string_view bytes, bool force);

// The same for a file written piece by piece at offsets (a PLY whose parts arrive in turn):
// a temporary file in the same folder, renamed into place by commit(); removed if the object
// goes away uncommitted, so a failure never leaves a partial output.
class PartialFile {
 public:
  PartialFile() = default;
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;
  ~PartialFile();
  std::optional<Status> open(const std::string& path, bool force);
  bool write_at(uint64_t offset, std::string_view bytes);
  std::optional<Status> commit();

 private:
  std::string path_, tmp_;
  int fd_ = -1;
};

}  // namespace quadzip::io
