#include "part_writers.h"

namespace quadzip::cli {

bool PlyPartWriter::begin(const StreamTotals& t) {
  totals_ = t;
  header_ = io::ply_header(t.vertices, t.faces);
  return put(0, header_);
}

bool PlyPartWriter::part(const DecodedPart& d) {
  buffer_.clear();
  io::append_ply_vertices(d.positions, buffer_);
  if (!put(io::ply_vertex_offset(header_.size(), d.first_vertex), buffer_)) return false;
  buffer_.clear();
  if (!io::append_ply_faces(d.face_offsets, d.corners, buffer_)) {
    error_ = "a face has more than 255 corners; write OBJ";
    return false;
  }
  if (!put(io::ply_face_offset(header_.size(), totals_.vertices, d.first_face, d.first_corner), buffer_)) return false;
  progress_.set_fraction(double(d.index + 1) / double(d.count));
  return true;
}

uint64_t PlyPartWriter::bytes() const {
  return io::ply_face_offset(header_.size(), totals_.vertices, totals_.faces, totals_.corners);
}

bool PlyPartWriter::put(uint64_t offset, std::string_view bytes) {
  if (file_.write_at(offset, bytes)) return true;
  error_ = "write failed (disk full?); nothing written";
  return false;
}

bool ObjPartWriter::begin(const StreamTotals& t) {
  totals_ = t;
  return true;
}

bool ObjPartWriter::part(const DecodedPart& d) {
  if (file_) buffer_.clear();
  io::append_obj_vertices(d.positions, buffer_);
  io::append_obj_faces(d.face_offsets, d.corners, buffer_);
  if (file_) {
    if (!file_->write_at(written_, buffer_)) {
      error_ = "write failed (disk full?); nothing written";
      return false;
    }
    written_ += buffer_.size();
  } else {
    written_ = buffer_.size();
  }
  progress_.set_fraction(double(d.index + 1) / double(d.count));
  return true;
}

}  // namespace quadzip::cli
