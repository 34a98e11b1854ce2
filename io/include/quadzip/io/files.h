// Files: whole-file reading, mesh files told apart by their first line, and atomic output.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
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

// A file's bytes without a copy: mapped read-only when it is a regular file (reading a 29 MB
// PLY into a fresh buffer took 24-43 ms here with huge pages and 95 ms without, all before the
// threads start; mapping it, 5), read into memory otherwise (a pipe, an empty file) or when
// given a buffer (standard input). As with every program that maps its input, a file cut
// short by another program while it is mapped ends this one (SIGBUS).
class FileBytes {
 public:
  FileBytes() = default;
  explicit FileBytes(std::vector<uint8_t> owned) : owned_(std::move(owned)) {}
  FileBytes(FileBytes&& other) noexcept;
  FileBytes& operator=(FileBytes&& other) noexcept;
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes();

  static Result<FileBytes> read(const std::string& path);

  std::span<const uint8_t> bytes() const { return map_ ? std::span<const uint8_t>(map_, size_) : owned_; }
  std::string_view text() const { return {reinterpret_cast<const char*>(bytes().data()), bytes().size()}; }
  size_t size() const { return bytes().size(); }
  // Bytes [begin, end) will not be read again: a mapped file's whole pages among them leave
  // the process's resident set (the file's cache keeps them). Reading them after is allowed.
  void release(size_t begin, size_t end) const;

 private:
  const uint8_t* map_ = nullptr;  // or nullptr: the bytes are owned_
  size_t size_ = 0;
  std::vector<uint8_t> owned_;
};

// Writes through a temporary file in the same folder and renames it into place, so a
// failure never leaves a partial output. Refuses to replace an existing file unless `force`.
std::optional<Status> write_file_atomic(const std::string& path, std::string_view bytes, bool force);

// The same for a file written piece by piece at offsets (a PLY whose parts arrive in turn):
// a temporary file in the same folder, renamed into place by commit(); removed if the object
// goes away uncommitted, so a failure never leaves a partial output; and by
// remove_partial_files() (below) if the process must end at once.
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
  int slot_ = -1;  // in the registry of open partial files, or -1
};

// Removes the temporary file of every PartialFile open in the process. Async-signal-safe (no
// locks, no allocation): for a handler that ends the process, such as one for SIGBUS, raised
// when a mapped input is cut short while an output is being written from it.
void remove_partial_files() noexcept;

}  // namespace quadzip::io
