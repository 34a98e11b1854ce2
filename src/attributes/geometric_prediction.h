// Attribute predictions that use the decoded positions (docs/FORMAT.md 8.2, minor version 2).
// A texture map is locally close to a similarity of the surface, so the shape of the 3D face
// says where an unknown corner lies relative to known ones in UV; a normal is close to the
// mean of the geometric normals of the faces that share it. Both sides run this code on the
// same decoded positions in IEEE double without fused multiply-add (CMake: -ffp-contract=off),
// so encoder and decoder predict bit-identically.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>

namespace quadzip::attr {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 sub(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 position(std::span<const float> p, uint32_t v) {
  return {double(p[3 * size_t{v}]), double(p[3 * size_t{v} + 1]), double(p[3 * size_t{v} + 2])};
}

struct Uv {
  double u = 0, v = 0;
};

// Edge ab with a known corner g on one side and the unknown c on the other (faces across ab):
// in the frame of ab (t along it, h across it, in units of |ab|) the texture map is the affine
// map that fits a, b and g; c's UV is that map at c's position unfolded across ab. False if g
// (nearly) lies on the edge.
inline bool unfold_across(Vec3 pa, Vec3 pb, Vec3 pg, Vec3 pc, Uv a, Uv b, Uv g, Uv& out) {
  const Vec3 e = sub(pb, pa);
  const double ee = dot(e, e);
  if (!(ee > 0) || !std::isfinite(ee)) return false;
  const auto frame = [&](Vec3 p, double& t, double& h) {
    const Vec3 w = sub(p, pa);
    t = dot(w, e) / ee;
    const Vec3 perp = {w.x - t * e.x, w.y - t * e.y, w.z - t * e.z};
    h = std::sqrt(dot(perp, perp) / ee);
  };
  double tg, hg, tc, hc;
  frame(pg, tg, hg);
  frame(pc, tc, hc);
  if (!(hg > 1e-6)) return false;
  const double du = b.u - a.u, dv = b.v - a.v;
  const double mu = (g.u - a.u - tg * du) / hg, mv = (g.v - a.v - tg * dv) / hg;
  out = {a.u + tc * du - hc * mu, a.v + tc * dv - hc * mv};
  return std::isfinite(out.u) && std::isfinite(out.v);
}

// Quad (c, n1, o, n2) with the UVs of n1, o, n2 known: the affine map that takes the edges at o
// to their UVs, applied to c (least squares on the two edges; a flat parallelogram gives the
// parallelogram rule). False if the edges at o are (nearly) parallel.
inline bool affine_quad(Vec3 pc, Vec3 pn1, Vec3 po, Vec3 pn2, Uv n1, Uv o, Uv n2, Uv& out) {
  const Vec3 a = sub(pn1, po), b = sub(pn2, po), w = sub(pc, po);
  const double aa = dot(a, a), ab = dot(a, b), bb = dot(b, b);
  const double det = aa * bb - ab * ab;
  if (!(det > 1e-12 * aa * bb) || !std::isfinite(det)) return false;
  const double aw = dot(a, w), bw = dot(b, w);
  const double alpha = (aw * bb - bw * ab) / det, beta = (bw * aa - aw * ab) / det;
  out = {o.u + alpha * (n1.u - o.u) + beta * (n2.u - o.u), o.v + alpha * (n1.v - o.v) + beta * (n2.v - o.v)};
  return std::isfinite(out.u) && std::isfinite(out.v);
}

// Newell's normal of a polygon (twice its vector area), added to `sum`.
inline void add_face_normal(std::span<const float> positions, std::span<const uint32_t> corners, Vec3& sum) {
  for (size_t j = 0; j < corners.size(); ++j) {
    const Vec3 p = position(positions, corners[j]), q = position(positions, corners[(j + 1) % corners.size()]);
    sum.x += (p.y - q.y) * (p.z + q.z);
    sum.y += (p.z - q.z) * (p.x + q.x);
    sum.z += (p.x - q.x) * (p.y + q.y);
  }
}

}  // namespace quadzip::attr
