// OBJ writer and atomic file output. Coordinates use std::to_chars's shortest round-trip form,
// so every float32 reads back bit for bit.
#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <sys/stat.h>
#include <unistd.h>

#include "obj.h"

namespace quadzip::io {

std::string write_obj(const Mesh& m) {
  std::string out;
  out.reserve(m.vertex_count() * 40 + m.face_indices.size() * 8);
  char buf[64];
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    out += 'v';
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      auto r = std::to_chars(buf, buf + sizeof buf, m.positions[3 * v + a]);
      out.append(buf, r.ptr);
    }
    out += '\n';
  }
  for (size_t f = 0; f < m.face_count(); ++f) {
    out += 'f';
    for (uint32_t v : m.face(f)) {
      out += ' ';
      auto r = std::to_chars(buf, buf + sizeof buf, uint64_t{v} + 1);
      out.append(buf, r.ptr);
    }
    out += '\n';
  }
  return out;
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
