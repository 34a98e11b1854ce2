// The traversal order of a triangle mesh's positions (geometry/traversal.h, FORMAT.md 6.7):
// every vertex once, isolated ones last; coded in either order a mesh comes back exactly, the
// encoder keeps the smaller; the order's bit on a mesh that is not all triangles is corrupt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/byte_io.h"
#include "geometry/geometry_codec.h"
#include "geometry/traversal.h"
#include "quadzip/io.h"
#include "random_meshes.h"
#include "stream/container.h"
#include "stream/position_order_testing.h"

using namespace quadzip;
namespace qt = quadzip::gen;

namespace {

struct ForceOrder {
  explicit ForceOrder(stream::PositionOrder o) { stream::choose_position_order_for_testing(o); }
  ~ForceOrder() { stream::choose_position_order_for_testing(stream::PositionOrder::kSmaller); }
};

// A scan-like triangle mesh: a torus of jittered triangles, relabelled.
Mesh jittered_triangles(std::mt19937& rng, uint32_t n) {
  return qt::relabel(rng, qt::split_quads(rng, qt::jittered_torus(rng, n, 0.3), 1.0));
}

struct Coded {
  std::vector<uint8_t> bytes;
  StreamInfo info;
};

Coded code(const Mesh& m, uint32_t bits) {
  EncodeOptions o;
  o.quantization_bits = bits;
  EncodeReport rep;
  auto e = encode(m, o, &rep);
  EXPECT_TRUE(e.ok()) << e.status().message;
  if (!e.ok()) return {};
  auto d = decode(e.value());
  EXPECT_TRUE(d.ok()) << d.status().message;
  if (!d.ok()) return {};
  const auto diff = io::compare_roundtrip(m, d.value(), rep, bits ? rep.max_error * 1.0001 + 1e-6 : 0);
  EXPECT_FALSE(diff.has_value()) << *diff;
  auto info = inspect(e.value());
  EXPECT_TRUE(info.ok());
  return {std::move(e.value()), info.ok() ? info.value() : StreamInfo{}};
}

}  // namespace

TEST(Traversal, VisitsEveryVertexOnceIsolatedLast) {
  std::mt19937 rng(5);
  Mesh m = jittered_triangles(rng, 12);
  const uint32_t nv = uint32_t(m.vertex_count()) + 3;  // three isolated vertices
  const std::vector<uint32_t> order = geom::prediction_degree_order(nv, m.face_indices);
  ASSERT_EQ(order.size(), nv);
  std::vector<uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (uint32_t i = 0; i < nv; ++i) ASSERT_EQ(sorted[i], i);
  EXPECT_EQ(order[nv - 3], nv - 3);
  EXPECT_EQ(order[nv - 1], nv - 1);
  // Each face's first vertices come in the order the traversal met them: the first three
  // are the first face's next, previous and own corner.
  EXPECT_EQ(order[0], m.face_indices[1]);
  EXPECT_EQ(order[1], m.face_indices[2]);
  EXPECT_EQ(order[2], m.face_indices[0]);
}

TEST(Traversal, EitherOrderComesBackExactlyAndTheSmallerIsKept) {
  std::mt19937 rng(9);
  const Mesh closed = jittered_triangles(rng, 64);
  // With holes and isolated vertices too: the decoder's order comes from the forward
  // decoder's twins, the encoder's from its own search, and they must agree.
  const Mesh holes = qt::delete_faces(rng, closed, 0.03);
  for (const Mesh* mesh : {&closed, &holes})
  for (uint32_t bits : {0u, 14u}) {
    const Mesh& m = *mesh;
    SCOPED_TRACE(bits);
    SCOPED_TRACE(mesh == &holes ? "holes" : "closed");
    Coded conquest, traversal;
    {
      const ForceOrder force(stream::PositionOrder::kConquest);
      conquest = code(m, bits);
    }
    {
      const ForceOrder force(stream::PositionOrder::kTraversal);
      traversal = code(m, bits);
    }
    const Coded chosen = code(m, bits);
    EXPECT_FALSE(conquest.info.traversal_order);
    EXPECT_TRUE(traversal.info.traversal_order);
    EXPECT_EQ(chosen.bytes.size(), std::min(conquest.bytes.size(), traversal.bytes.size()));
    EXPECT_EQ(chosen.info.traversal_order, traversal.bytes.size() < conquest.bytes.size());
    // On irregular triangles more vertices have several parallelograms in traversal order.
    EXPECT_LT(traversal.info.bytes_geometry, conquest.info.bytes_geometry);
  }
}

TEST(Traversal, TheOrderBitOnAMeshOfOtherFacesIsCorrupt) {
  const Mesh quads = qt::torus_grid(6, 5);
  auto e = encode(quads);
  ASSERT_TRUE(e.ok());
  auto c = read_container(e.value());
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.value().sections.size(), 2u);
  const std::vector<uint8_t> conn(c.value().sections[0].bytes.begin(), c.value().sections[0].bytes.end());
  std::vector<uint8_t> geo(c.value().sections[1].bytes.begin(), c.value().sections[1].bytes.end());
  geom::mark_traversal_order(geo);
  ASSERT_TRUE(geom::in_traversal_order(geo));
  const Section forged[] = {{uint8_t(SectionId::kConnectivity), conn}, {uint8_t(SectionId::kGeometry), geo}};
  const auto d = decode(write_container(forged, kFormatMajor, 0));
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code, Error::kCorrupt);
}

// A forged vertex count (which no data backs: isolated vertices cost nothing in the
// connectivity) must not size the traversal's arrays: the stream is refused, nothing huge is
// allocated first.
TEST(Traversal, AForgedVertexCountAllocatesNothing) {
  std::mt19937 rng(4);
  const Mesh m = jittered_triangles(rng, 16);
  std::vector<uint8_t> bytes;
  {
    const ForceOrder force(stream::PositionOrder::kTraversal);
    auto e = encode(m);
    ASSERT_TRUE(e.ok());
    bytes = std::move(e.value());
  }
  auto c = read_container(bytes);
  ASSERT_TRUE(c.ok());
  ASSERT_EQ(c.value().sections.size(), 2u);
  core::ByteReader in(c.value().sections[0].bytes);
  (void)in.varint();  // the vertex count, replaced by one near 2^32
  core::ByteWriter conn;
  conn.varint(0xfffffffeull);
  conn.bytes(in.bytes(in.remaining()));
  const std::vector<uint8_t> geo(c.value().sections[1].bytes.begin(), c.value().sections[1].bytes.end());
  ASSERT_TRUE(geom::in_traversal_order(geo));
  const Section forged[] = {{uint8_t(SectionId::kConnectivity), conn.buffer()}, {uint8_t(SectionId::kGeometry), geo}};
  const auto d = decode(write_container(forged, kFormatMajor, 0));
  EXPECT_FALSE(d.ok());
}
