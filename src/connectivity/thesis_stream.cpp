// Connectivity section, format v1 (docs/FORMAT.md). The thesis stores one ASCII byte per quad
// and leaves the rest to bzip2; v1 stores the same symbols as plainly as possible (4 bits per
// opcode), so that it stays a faithful, readable baseline. Entropy coding is format v2's job.
#include "connectivity/thesis_stream.h"

#include "connectivity/opcodes.h"
#include "core/status.h"

namespace quadzip::conn {
namespace {

// Edge bit i of a HOLE record is forced to 0 when either endpoint is new; only the others
// are stored. Must match on both sides.
bool edge_bit_free(const uint8_t* vbits, uint32_t k, uint32_t i) {
  auto vis = [&](uint32_t j) { return j < 2 || j == k ? true : vbits[j - 2] != 0; };
  return vis(i) && vis(i + 1);
}

class BitWriter {
 public:
  void put(bool b) {
    if (n_ % 8 == 0) bytes_.push_back(0);
    if (b) bytes_.back() |= static_cast<uint8_t>(1u << (n_ % 8));
    ++n_;
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
  size_t n_ = 0;
};

}  // namespace

void write_thesis_stream(const ConnectivityCode& c, core::ByteWriter& out) {
  out.varint(c.vertex_count);
  out.varint(c.quad_count);
  out.varint(c.hole_count);
  out.varint(c.roots.size());
  for (const ComponentRoot& r : c.roots) out.varint(uint64_t{r.degree} << 1 | r.hole);
  out.varint(c.ops.size());
  for (size_t i = 0; i < c.ops.size(); i += 2)
    out.u8(static_cast<uint8_t>(c.ops[i] | (i + 1 < c.ops.size() ? c.ops[i + 1] << 4 : 0)));
  BitWriter bits;
  size_t at = 0;
  for (uint32_t k : c.hole_degrees) {
    out.varint(k - 3);
    const uint8_t* vb = &c.hole_bits[at];
    for (uint32_t i = 0; i + 2 < k; ++i) bits.put(vb[i]);
    for (uint32_t i = 1; i < k; ++i)
      if (edge_bit_free(vb, k, i)) bits.put(vb[k - 2 + i - 1]);
    at += 2 * k - 3;
  }
  out.varint(bits.bytes().size());
  out.bytes(bits.bytes());
  out.varint(c.handles.size());
  uint32_t prev_face = 0;
  for (const HandleRecord& h : c.handles) {
    out.varint(h.face - prev_face);
    out.varint(h.local - 1);
    out.varint(h.face - h.gate_face - 1);
    out.varint(h.gate_local);
    prev_face = h.face;
  }
}

Result<ConnectivityCode> read_thesis_stream(std::span<const uint8_t> section) {
  core::ByteReader in(section);
  auto bad = [](const char* what) { return make_error(Error::kCorrupt, what); };
  ConnectivityCode c;
  const uint64_t nv = in.varint(), nq = in.varint(), nh = in.varint(), ncomp = in.varint();
  if (!in.ok()) return make_error(Error::kTruncated, "connectivity header truncated");
  if (nv > 0xfffffffeu || nq > 0x1fffffffu || nh > nq * 4 || ncomp > nq)
    return bad("connectivity counts out of range");
  if (ncomp > in.remaining()) return bad("more components than bytes");  // >= 1 byte each
  c.vertex_count = static_cast<uint32_t>(nv);
  c.quad_count = static_cast<uint32_t>(nq);
  c.hole_count = static_cast<uint32_t>(nh);
  c.roots.reserve(ncomp);
  for (uint64_t i = 0; i < ncomp; ++i) {
    const uint64_t x = in.varint();
    if (!in.ok()) return make_error(Error::kTruncated, "component headers truncated");
    if ((x >> 1) > 4 * nq || (x >> 1) < 3) return bad("component root degree out of range");
    c.roots.push_back({(x & 1) != 0, static_cast<uint32_t>(x >> 1)});
  }
  const uint64_t nops = in.varint();
  if (!in.ok()) return make_error(Error::kTruncated, "opcode count truncated");
  if (nops != nq + nh - ncomp) return bad("opcode count does not match faces minus components");
  if ((nops + 1) / 2 > in.remaining()) return make_error(Error::kTruncated, "opcodes truncated");
  auto packed = in.bytes((nops + 1) / 2);
  c.ops.resize(nops);
  size_t hole_ops = 0;
  for (uint64_t i = 0; i < nops; ++i) {
    const uint8_t op = (packed[i / 2] >> (4 * (i & 1))) & 15;
    if (op < 1 || op > kOpHole) return bad("bad opcode");
    c.ops[i] = op;
    hole_ops += op == kOpHole;
  }
  if ((nops & 1) && (packed.back() >> 4)) return bad("nonzero opcode padding");
  if (hole_ops > in.remaining()) return make_error(Error::kTruncated, "HOLE records truncated");
  c.hole_degrees.reserve(hole_ops);
  uint64_t hole_edges = 0;
  for (size_t i = 0; i < hole_ops; ++i) {
    const uint64_t k = in.varint() + 3;
    if (!in.ok()) return make_error(Error::kTruncated, "HOLE records truncated");
    hole_edges += k;
    if (k > 4 * nq || hole_edges > 4 * nq) return bad("HOLE degree out of range");
    c.hole_degrees.push_back(static_cast<uint32_t>(k));
  }
  const uint64_t nbytes = in.varint();
  if (!in.ok() || nbytes > in.remaining())
    return make_error(Error::kTruncated, "HOLE bits truncated");
  auto bitbytes = in.bytes(nbytes);
  size_t bit = 0;
  auto next_bit = [&](uint8_t& out) {
    if (bit >= 8 * bitbytes.size()) return false;
    out = (bitbytes[bit / 8] >> (bit % 8)) & 1;
    ++bit;
    return true;
  };
  c.hole_bits.reserve(2 * hole_edges);
  for (uint32_t k : c.hole_degrees) {
    const size_t at = c.hole_bits.size();
    c.hole_bits.resize(at + 2 * k - 3, 0);
    for (uint32_t i = 0; i + 2 < k; ++i)
      if (!next_bit(c.hole_bits[at + i])) return bad("HOLE bits run out");
    for (uint32_t i = 1; i < k; ++i)
      if (edge_bit_free(&c.hole_bits[at], k, i) && !next_bit(c.hole_bits[at + k - 2 + i - 1]))
        return bad("HOLE bits run out");
  }
  if ((bit + 7) / 8 != bitbytes.size()) return bad("HOLE bit string has extra bytes");
  for (size_t b = bit; b < 8 * bitbytes.size(); ++b)
    if ((bitbytes[b / 8] >> (b % 8)) & 1) return bad("nonzero HOLE bit padding");

  const uint64_t nhandles = in.varint();
  if (!in.ok()) return make_error(Error::kTruncated, "handle count truncated");
  if (nhandles > in.remaining() / 4) return make_error(Error::kTruncated, "handles truncated");
  c.handles.reserve(nhandles);
  uint64_t face = 0;
  const uint64_t nfaces = nq + nh;
  for (uint64_t i = 0; i < nhandles; ++i) {
    face += in.varint();
    const uint64_t local = in.varint() + 1, back = in.varint() + 1, gate_local = in.varint();
    if (!in.ok()) return make_error(Error::kTruncated, "handles truncated");
    if (face >= nfaces || back > face || local > 4 * nq || gate_local > 4 * nq)
      return bad("handle record out of range");
    c.handles.push_back({static_cast<uint32_t>(face), static_cast<uint32_t>(local),
                         static_cast<uint32_t>(face - back), static_cast<uint32_t>(gate_local)});
  }
  if (in.remaining() != 0) return bad("trailing bytes in the connectivity section");
  return c;
}

}  // namespace quadzip::conn
