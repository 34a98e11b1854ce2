// Edge Table arithmetic (thesis 4.2.1) and the first-offender errors of the encoder's checks.
#include <gtest/gtest.h>

#include "connectivity/edge_table.h"
#include "random_meshes.h"

using namespace quadzip;
using namespace quadzip::conn;
using quadzip::gen::make_mesh;

namespace {
const gen::Faces kCube = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                              {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
}

TEST(EdgeTable, QuadArithmeticFollowsTheThesis) {
  auto t = build_edge_table(make_mesh(8, kCube));
  ASSERT_TRUE(t.ok()) << t.status().message;
  const EdgeTable& et = t.value();
  EXPECT_EQ(et.quad_count(), 6u);
  EXPECT_EQ(et.hole_count(), 0u);
  for (uint32_t h = 0; h < 24; ++h) {
    const HalfEdgeId c(h);
    EXPECT_EQ(et.face(c).v, h / 4);                                   // c.q = c / 4
    EXPECT_EQ(et.next(c).v, 4 * (h / 4) + (h + 1) % 4);               // c.n
    EXPECT_EQ(et.prev(c).v, 4 * (h / 4) + (h + 3) % 4);               // c.p
    EXPECT_EQ(et.next(et.next(c)).v, 4 * (h / 4) + (h + 2) % 4);      // c.f
    EXPECT_EQ(et.twin(et.twin(c)).v, h);                              // c.o.o = c
    EXPECT_EQ(et.start(et.twin(c)).v, et.start(et.next(c)).v);        // twin runs backwards
    EXPECT_NE(et.face(et.twin(c)).v, h / 4);
  }
}

TEST(EdgeTable, BorderLoopsBecomeHoleFacesTwinningTheBorder) {
  auto t = build_edge_table(gen::tube(5, 2));  // two border loops of 5 edges
  ASSERT_TRUE(t.ok()) << t.status().message;
  const EdgeTable& et = t.value();
  ASSERT_EQ(et.hole_count(), 2u);
  for (uint32_t f = et.quad_count(); f < et.face_count(); ++f) {
    EXPECT_TRUE(et.is_hole(FaceId(f)));
    EXPECT_EQ(et.face_degree(FaceId(f)), 5u);
    HalfEdgeId h = et.face_start(FaceId(f));
    for (int i = 0; i < 5; ++i, h = et.next(h)) {
      EXPECT_EQ(et.face(h).v, f);
      EXPECT_LT(et.face(et.twin(h)).v, et.quad_count());
      EXPECT_EQ(et.start(et.twin(h)).v, et.start(et.next(h)).v);
      EXPECT_EQ(et.prev(et.next(h)).v, h.v);
    }
  }
}

TEST(EdgeTable, MixedDegreesKeepQuadsInTheThesisLayout) {
  // A cube with one side split into two triangles.
  gen::Faces f = kCube;
  f[3] = {2, 3, 7};
  f.push_back({2, 7, 6});
  auto t = build_edge_table(make_mesh(8, f));
  ASSERT_TRUE(t.ok()) << t.status().message;
  EXPECT_EQ(t.value().quad_count(), 5u);
  EXPECT_EQ(t.value().polygon_count(), 2u);
  EXPECT_EQ(t.value().hole_count(), 0u);
  EXPECT_EQ(t.value().input_face(FaceId(3)), 4u);  // quads first, in input order
  EXPECT_EQ(t.value().input_face(FaceId(5)), 3u);  // then the triangles
  EXPECT_TRUE(t.value().is_polygon(FaceId(6)));
  EXPECT_EQ(t.value().face_degree(FaceId(6)), 3u);
}

TEST(EdgeTable, RejectsFacesWithFewerThanThreeCorners) {
  Mesh m = make_mesh(8, kCube);
  m.add_face(std::vector<uint32_t>{0, 1});
  auto t = build_edge_table(m);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code, Error::kDegenerateFace);
  EXPECT_EQ(t.status().face, 6);
  EXPECT_NE(t.status().message.find("face 7 has 2 corners"), std::string::npos);
}

TEST(EdgeTable, FormatOneRefusesPolygonsNamingTheFace) {
  gen::Faces f = kCube;
  f[3] = {2, 3, 7};
  f.push_back({2, 7, 6});
  EncodeOptions opt;
  opt.format = 1;
  auto e = encode(make_mesh(8, f), opt);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.status().code, Error::kNotQuad);
  EXPECT_EQ(e.status().face, 3);
  EXPECT_NE(e.status().message.find("face 4 has 3 corners"), std::string::npos);
}

TEST(EdgeTable, RejectsDegenerateQuad) {
  gen::Faces f = kCube;
  f[1] = {4, 5, 4, 7};
  auto t = build_edge_table(make_mesh(8, f));
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code, Error::kDegenerateFace);
  EXPECT_NE(t.status().message.find("vertex 5 appears twice"), std::string::npos);
}

TEST(EdgeTable, RejectsIndexOutOfRange) {
  auto t = build_edge_table(make_mesh(3, {{0, 1, 2, 3}}));
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code, Error::kBadIndex);
}

TEST(EdgeTable, RejectsInconsistentOrientationNamingTheEdge) {
  gen::Faces f = kCube;
  f[2] = {4, 5, 1, 0};  // flipped
  auto t = build_edge_table(make_mesh(8, f));
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code, Error::kInconsistentOrientation);
  EXPECT_NE(t.status().message.find("edge ("), std::string::npos);
}

TEST(EdgeTable, RejectsNonManifoldEdge) {
  // Three quads on edge (0,1).
  auto t = build_edge_table(make_mesh(8, {{0, 1, 2, 3}, {1, 0, 4, 5}, {0, 1, 6, 7}}));
  ASSERT_FALSE(t.ok());
  // The third face repeats the directed edge 0->1 of the first; three faces on the edge.
  EXPECT_EQ(t.status().code, Error::kNonManifoldEdge);
}

TEST(EdgeTable, RejectsTwoCubesSharingOneVertex) {
  gen::Faces f = kCube;
  for (auto q : kCube) {
    for (uint32_t& v : q) v = v == 6 ? 6 : v + 8;  // second cube touching at vertex 6
    f.push_back(q);
  }
  auto t = build_edge_table(make_mesh(16, f));
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code, Error::kNonManifoldVertex);
  EXPECT_NE(t.status().message.find("vertex 7"), std::string::npos) << t.status().message;
}

TEST(EdgeTable, RejectsPinchedBorderVertex) {
  // Two quads touching at one corner: the vertex is on the border twice.
  auto t = build_edge_table(make_mesh(7, {{0, 1, 2, 3}, {2, 4, 5, 6}}));
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.status().code, Error::kNonManifoldVertex);
  EXPECT_NE(t.status().message.find("vertex 3"), std::string::npos) << t.status().message;
}

// The encoder's table reads the mesh's own index array when the quads come first; otherwise it
// copies them into table order. Either way it must be the same table as the copying build.
TEST(EdgeTable, ABorrowedIndexArrayGivesTheSameTable) {
  gen::Faces quads_first = kCube, polygons_first = kCube;
  quads_first[3] = {2, 3, 7};
  quads_first.push_back({2, 7, 6});
  polygons_first[0] = {0, 3, 2};
  polygons_first.push_back({0, 2, 1});
  std::swap(polygons_first[1], polygons_first.back());  // a triangle before a quad
  gen::Faces open = kCube;
  open.pop_back();  // a hole: hole half-edges follow the real ones
  for (const gen::Faces& f : {kCube, quads_first, polygons_first, open}) {
    const Mesh m = make_mesh(8, f);
    auto copied = build_edge_table(m), borrowed = build_edge_table(m, /*borrow=*/true);
    ASSERT_TRUE(copied.ok() && borrowed.ok());
    const EdgeTable &a = copied.value(), &b = borrowed.value();
    ASSERT_EQ(a.half_edge_count(), b.half_edge_count());
    ASSERT_EQ(a.face_count(), b.face_count());
    for (uint32_t h = 0; h < a.half_edge_count(); ++h) {
      EXPECT_EQ(a.start(HalfEdgeId(h)).v, b.start(HalfEdgeId(h)).v) << h;
      EXPECT_EQ(a.twin(HalfEdgeId(h)).v, b.twin(HalfEdgeId(h)).v) << h;
      EXPECT_EQ(a.face(HalfEdgeId(h)).v, b.face(HalfEdgeId(h)).v) << h;
    }
    for (uint32_t q = 0; q < a.quad_count() + a.polygon_count(); ++q)
      EXPECT_EQ(a.input_face(FaceId(q)), b.input_face(FaceId(q)));
  }
  // The table of the mesh whose triangle comes first names input faces out of order.
  auto t = build_edge_table(make_mesh(8, polygons_first), /*borrow=*/true);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t.value().input_face(FaceId(0)), 2u);  // input faces 0 and 1 are triangles
  EXPECT_EQ(t.value().input_face(FaceId(t.value().quad_count())), 0u);
}
