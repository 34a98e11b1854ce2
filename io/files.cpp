// Whole-file reading, mesh files told apart by their first line, and atomic output.
#include "quadzip/io/files.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sys/stat.h>
#include <unistd.h>

#include "quadzip/io/obj.h"
#include "quadzip/io/ply.h"

namespace quadzip::io {

namespace {

// What a file that is not OBJ text is, by its first bytes, for the error that refuses it.
std::string what_binary_is(std::string_view text) {
  struct Magic {
    std::string_view bytes, what;
  };
  static constexpr Magic kKnown[] = {
      {"QZIP", "a quadzip stream already (`quadzip decompress` restores its mesh)"},
      {"\x7f" "ELF", "an ELF executable"},
      {"\x89PNG", "a PNG image"},
      {"\xff\xd8\xff", "a JPEG image"},
      {"\x1f\x8b", "gzip-compressed data (decompress it first)"},
      {"\xfd" "7zXZ", "xz-compressed data (decompress it first)"},
      {"PK\x03\x04", "a zip archive"},
      {"glTF", "a binary glTF file"},
      {"DRACO", "a Draco file"},
      {"%PDF", "a PDF document"},
  };
  for (const Magic& m : kKnown)
    if (text.substr(0, m.bytes.size()) == m.bytes) return std::string(m.what);
  return {};
}

// The first byte that no OBJ text holds (NUL or another control character), within the first
// 64 KiB, or npos. UTF-8 in names and comments passes.
size_t first_binary_byte(std::string_view text) {
  const size_t n = std::min<size_t>(text.size(), 1 << 16);
  for (size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v') return i;
  }
  return std::string_view::npos;
}

}  // namespace

Result<MeshFile> parse_mesh(std::string_view text, const std::string& name,
                            const std::function<void(double)>& progress) {
  if (looks_like_ply(text)) return parse_ply(text, name);
  if (const std::string what = what_binary_is(text); !what.empty())
    return Status{Error::kInvalidArgument, name + ": not a mesh file: this is " + what};
  if (const size_t at = first_binary_byte(text); at != std::string_view::npos) {
    static constexpr char kHex[] = "0123456789abcdef";
    const auto c = static_cast<unsigned char>(text[at]);
    const size_t line = 1 + size_t(std::count(text.begin(), text.begin() + ptrdiff_t(at), '\n'));
    return Status{Error::kInvalidArgument, name + ":" + std::to_string(line) + ": not an OBJ or PLY text file: byte " +
                                               std::to_string(at) + " is binary (0x" + kHex[c >> 4] + kHex[c & 15] + ")"};
  }
  return parse_obj(text, name, progress);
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

PartialFile::~PartialFile() {
  if (fd_ >= 0) ::close(fd_), ::unlink(tmp_.c_str());
}

std::optional<Status> PartialFile::open(const std::string& path, bool force) {
  struct stat st;
  if (!force && ::stat(path.c_str(), &st) == 0)
    return Status{Error::kInvalidArgument, path + ": exists; use --force to overwrite it"};
  path_ = path;
  tmp_ = path + ".tmp.XXXXXX";
  fd_ = ::mkstemp(tmp_.data());
  if (fd_ < 0) return Status{Error::kInvalidArgument, path + ": cannot create a file here"};
  return std::nullopt;
}

bool PartialFile::write_at(uint64_t offset, std::string_view bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::pwrite(fd_, bytes.data() + done, bytes.size() - done, off_t(offset + done));
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

std::optional<Status> PartialFile::commit() {
  const bool ok = ::fsync(fd_) == 0;
  ::fchmod(fd_, 0644);
  const bool closed = ::close(fd_) == 0;
  fd_ = -1;
  if (!ok || !closed || ::rename(tmp_.c_str(), path_.c_str()) != 0) {
    ::unlink(tmp_.c_str());
    return Status{Error::kInvalidArgument, path_ + ": write failed (disk full?); nothing written"};
  }
  return std::nullopt;
}

}  // namespace quadzip::io
