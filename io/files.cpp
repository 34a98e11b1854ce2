// Whole-file reading, mesh files told apart by their first line, and atomic output.
#include "quadzip/io/files.h"

#include <cstdio>
#include <cstdlib>
#include <sys/stat.h>
#include <unistd.h>

#include "quadzip/io/obj.h"
#include "quadzip/io/ply.h"

namespace quadzip::io {

Result<MeshFile> parse_mesh(std::string_view text, const std::string& name,
                            const std::function<void(double)>& progress) {
  return looks_like_ply(text) ? parse_ply(text, name) : parse_obj(text, name, progress);
}

Result<MeshFile> read_mesh(const std::string& path, const std::function<void(double)>& progress) {
  auto data = read_file(path);
  if (!data.ok()) return data.status();
  const auto& d = data.value();
  return parse_mesh(std::string_view(reinterpret_cast<const char*>(d.data()), d.size()), path, progress);
}

Result<std::vector<uint8_t>> read_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Status{Error::kInvalidArgument, path + ": cannot open for reading"};
  std::vector<uint8_t> data;
  uint8_t buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) data.insert(data.end(), buf, buf + n);
  const bool err = std::ferror(f);
  std::fclose(f);
  if (err) return Status{Error::kInvalidArgument, path + ": read error"};
  return data;
}

std::optional<Status> write_file_atomic(const std::string& path, std::string_view bytes, bool force) {
  struct stat st;
  if (!force && ::stat(path.c_str(), &st) == 0)
    return Status{Error::kInvalidArgument, path + ": exists; use --force to overwrite it"};
  std::string tmp = path + ".tmp.XXXXXX";
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) return Status{Error::kInvalidArgument, path + ": cannot create a file here"};
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  const bool ok = done == bytes.size() && ::fsync(fd) == 0;
  ::fchmod(fd, 0644);
  if (::close(fd) != 0 || !ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    return Status{Error::kInvalidArgument, path + ": write failed (disk full?); nothing written"};
  }
  return std::nullopt;
}

}  // namespace quadzip::io
