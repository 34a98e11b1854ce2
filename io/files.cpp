// Whole-file reading, mesh files told apart by their first line, and atomic output.
#include "quadzip/io/files.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>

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
  auto file = FileBytes::read(path);
  if (!file.ok()) return file.status();
  return parse_mesh(file.value().text(), path, progress);
}

Result<std::vector<uint8_t>> read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status{Error::kInvalidArgument, path + ": cannot open for reading"};
  // One read into a buffer of the file's size, straight from the page cache (through stdio's
  // blocks and a growing vector, a large PLY was copied three times on the serial path before
  // the threads start); what a file without a size (a pipe, /proc) or one still growing holds
  // beyond that is read on in blocks.
  struct stat st;
  std::vector<uint8_t> data(::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) ? size_t(st.st_size) : 0);
  size_t used = 0;
  bool err = false;
  uint8_t block[1 << 16];
  for (;;) {
    const bool room = used < data.size();
    const ssize_t n = room ? ::read(fd, data.data() + used, data.size() - used) : ::read(fd, block, sizeof block);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      err = n < 0;
      break;
    }
    if (!room) data.insert(data.end(), block, block + n);
    used += size_t(n);
  }
  ::close(fd);
  if (err) return Status{Error::kInvalidArgument, path + ": read error"};
  data.resize(used);  // (a file that shrank meanwhile)
  return data;
}

FileBytes::FileBytes(FileBytes&& other) noexcept
    : map_(std::exchange(other.map_, nullptr)), size_(std::exchange(other.size_, 0)), owned_(std::move(other.owned_)) {}

FileBytes& FileBytes::operator=(FileBytes&& other) noexcept {
  FileBytes moved(std::move(other));  // (its destructor unmaps what this held)
  std::swap(map_, moved.map_);
  std::swap(size_, moved.size_);
  std::swap(owned_, moved.owned_);
  return *this;
}

FileBytes::~FileBytes() {
  if (map_) ::munmap(const_cast<uint8_t*>(map_), size_);
}

void FileBytes::release(size_t begin, size_t end) const {
  if (!map_) return;
  const uintptr_t page = uintptr_t(::sysconf(_SC_PAGESIZE));
  const uintptr_t from = (uintptr_t(map_) + begin + page - 1) / page * page;
  const uintptr_t to = (uintptr_t(map_) + std::min(end, size_)) / page * page;
  if (to > from) ::madvise(reinterpret_cast<void*>(from), to - from, MADV_DONTNEED);
}

Result<FileBytes> FileBytes::read(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Status{Error::kInvalidArgument, path + ": cannot open for reading"};
  struct stat st;
  void* map = MAP_FAILED;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0)
    map = ::mmap(nullptr, size_t(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);  // (a mapping outlives its descriptor)
  if (map == MAP_FAILED) {
    auto data = read_file(path);
    if (!data.ok()) return data.status();
    return FileBytes(std::move(data).value());
  }
  ::madvise(map, size_t(st.st_size), MADV_SEQUENTIAL);  // the parsers read it front to back
  FileBytes f;
  f.map_ = static_cast<const uint8_t*>(map);
  f.size_ = size_t(st.st_size);
  return f;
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

namespace {

// The temporary names of the open PartialFiles, for remove_partial_files(): fixed slots of
// atomic pointers, which a signal handler may read (a folder's decompression has at most one
// file open per thread). A file that finds no free slot is simply not listed.
constexpr int kPartialSlots = 1024;
std::atomic<const char*> g_partial_files[kPartialSlots];

int list_partial(const char* name) {
  for (int i = 0; i < kPartialSlots; ++i) {
    const char* none = nullptr;
    if (g_partial_files[i].compare_exchange_strong(none, name)) return i;
  }
  return -1;
}

void unlist_partial(int& slot) {
  if (slot >= 0) g_partial_files[slot].store(nullptr);
  slot = -1;
}

}  // namespace

void remove_partial_files() noexcept {
  for (std::atomic<const char*>& name : g_partial_files)
    if (const char* n = name.load()) ::unlink(n);
}

PartialFile::~PartialFile() {
  unlist_partial(slot_);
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
  slot_ = list_partial(tmp_.c_str());  // (tmp_ stays as it is until the file is done)
  return std::nullopt;
}

bool PartialFile::write_at(uint64_t offset, std::string_view bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::pwrite(fd_, bytes.data() + done, bytes.size() - done, off_t(offset + done));
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
#ifdef __linux__
  // Start this piece's write-back now, so that commit()'s fsync waits for the last pieces only
  // (decompressing 1M quads to PLY on 2 threads: fsync 21 -> 15 ms, the run 4 ms shorter).
  ::sync_file_range(fd_, off_t(offset), off_t(bytes.size()), SYNC_FILE_RANGE_WRITE);
#endif
  return true;
}

std::optional<Status> PartialFile::commit() {
  unlist_partial(slot_);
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
