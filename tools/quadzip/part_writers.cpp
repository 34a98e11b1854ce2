#include "part_writers.h"

namespace quadzip::cli {

bool PlyPartWriter::begin(const StreamTotals& t) {
  totals_ = t;
  header_ = io::ply_header(t.vertices, t.faces);
  return put(0, header_);
}

bool PlyPartWriter::prepare(const DecodedPart& d) {
  std::string bytes;
  io::append_ply_vertices(d.positions, bytes);
  if (!put(io::ply_vertex_offset(header_.size(), d.first_vertex), bytes)) return false;
  bytes.clear();
  if (!io::append_ply_faces(d.face_offsets, d.corners, bytes)) return fail("a face has more than 255 corners; write OBJ");
  return put(io::ply_face_offset(header_.size(), totals_.vertices, d.first_face, d.first_corner), bytes);
}

bool PlyPartWriter::part(const DecodedPart& d) {
  progress_.set_fraction(double(d.index + 1) / double(d.count));
  return true;
}

uint64_t PlyPartWriter::bytes() const {
  return io::ply_face_offset(header_.size(), totals_.vertices, totals_.faces, totals_.corners);
}

bool PlyPartWriter::put(uint64_t offset, std::string_view bytes) {
  return file_.write_at(offset, bytes) || fail("write failed (disk full?); nothing written");
}

bool PlyPartWriter::fail(const char* why) {
  std::lock_guard<std::mutex> lock(error_lock_);  // prepare() runs on several threads
  if (error_.empty()) error_ = why;
  return false;
}

bool ObjPartWriter::begin(const StreamTotals& t) {
  totals_ = t;
  texts_.assign(t.parts, {});
  return true;
}

bool ObjPartWriter::prepare(const DecodedPart& d) {
  if (d.index >= texts_.size()) return false;  // begin() said fewer parts: the decoder never does this
  std::string& text = texts_[d.index];  // this part's own slot: no other thread touches it now
  io::append_obj_vertices(d.positions, text);
  io::append_obj_faces(d.face_offsets, d.corners, text);
  return true;
}

bool ObjPartWriter::part(const DecodedPart& d) {
  std::string text = std::move(texts_[d.index]);
  texts_[d.index] = std::string();
  if (file_) {
    if (!file_->write_at(written_, text)) {
      error_ = "write failed (disk full?); nothing written";
      return false;
    }
    written_ += text.size();
  } else {
    buffer_ += text;
    written_ = buffer_.size();
  }
  seen_.vertices = d.first_vertex + d.positions.size() / 3;
  seen_.faces = d.first_face + (d.face_offsets.empty() ? 0 : d.face_offsets.size() - 1);
  progress_.set_fraction(double(d.index + 1) / double(d.count));
  return true;
}

}  // namespace quadzip::cli
