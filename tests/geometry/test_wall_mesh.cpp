// Wall queries: distances against the analytic pan, and sphere contacts that do not depend on
// the triangulation (one contact on a flat wall, two in a concave corner, one on a convex edge,
// push-back of a tunnelled centre).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "geometry/mesh_generators.hpp"
#include "geometry/stl.hpp"
#include "geometry/wall_mesh.hpp"

namespace pellet {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Deterministic uniform numbers in [0, 1) (splitmix64), the same on every platform.
struct Rng {
  uint64_t s;
  double next() {
    uint64_t z = (s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
};

std::vector<WallContact> contacts(const WallMesh& wall, const Vec3& c, double r) {
  std::vector<uint32_t> near;
  wall.triangles_near(c, r + wall.backside_margin(), near);
  std::vector<WallContact> out(16);
  out.resize(wall.sphere_contacts(c, r, near.data(), near.size(), out.data(), 16));
  return out;
}

void expect_same_contact(const WallContact& a, const WallContact& b, const char* what) {
  EXPECT_NEAR(a.overlap, b.overlap, 1e-12 * std::abs(b.overlap)) << what;
  EXPECT_NEAR(norm(a.normal - b.normal), 0, 1e-12) << what;
  EXPECT_NEAR(norm(a.point - b.point), 0, 1e-12) << what;
}

TEST(ClosestPointOnTriangle, Regions) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  uint8_t f;
  EXPECT_LT(norm(closest_point_on_triangle({0.2, 0.2, 1}, a, b, c, &f) - Vec3(0.2, 0.2, 0)), 1e-16);
  EXPECT_EQ(f, kFeatureFace);
  EXPECT_EQ(closest_point_on_triangle({0.5, -1, 0}, a, b, c, &f), Vec3(0.5, 0, 0));
  EXPECT_EQ(f, kFeatureEdge0 + 0);
  EXPECT_EQ(closest_point_on_triangle({1, 1, 0}, a, b, c, &f), Vec3(0.5, 0.5, 0));
  EXPECT_EQ(f, kFeatureEdge0 + 1);
  EXPECT_EQ(closest_point_on_triangle({-1, 0.5, 0}, a, b, c, &f), Vec3(0, 0.5, 0));
  EXPECT_EQ(f, kFeatureEdge0 + 2);
  EXPECT_EQ(closest_point_on_triangle({-1, -1, 3}, a, b, c, &f), a);
  EXPECT_EQ(f, kFeatureVertex0 + 0);
  EXPECT_EQ(closest_point_on_triangle({2, -0.5, 0}, a, b, c, &f), b);
  EXPECT_EQ(f, kFeatureVertex0 + 1);
  EXPECT_EQ(closest_point_on_triangle({-0.5, 2, 0}, a, b, c, &f), c);
  EXPECT_EQ(f, kFeatureVertex0 + 2);
}

TEST(WallMeshDistance, PanAgreesWithAnalyticWithinSagitta) {
  for (int n : {64, 256}) {
    const WallMesh wall(make_pan(0.28, 0.07, n, n / 8));
    const double R = 0.14, H = 0.07, sagitta = R * (1 - std::cos(kPi / n));
    Rng rng{static_cast<uint64_t>(n)};
    for (int i = 0; i < 400; ++i) {
      // Inside: distance = min(z, R - r); below the bottom: -z; outside the rim: r - R.
      const double a = 2 * kPi * rng.next(), z = H * (0.05 + 0.9 * rng.next());
      const double r_in = R * 0.95 * std::sqrt(rng.next());
      const Vec3 inside{r_in * std::cos(a), r_in * std::sin(a), z};
      EXPECT_NEAR(wall.distance(inside), std::min(z, R - r_in), sagitta) << n << " " << i;
      const Vec3 below{r_in * 0.9 * std::cos(a), r_in * 0.9 * std::sin(a), -z};
      EXPECT_NEAR(wall.distance(below), z, 1e-15);
      const double r_out = R + 0.02 * rng.next() + 2 * sagitta;
      const Vec3 outside{r_out * std::cos(a), r_out * std::sin(a), z};
      EXPECT_NEAR(wall.distance(outside), r_out - R, sagitta);
      const Vec3 q = wall.closest_point(inside);
      EXPECT_NEAR(norm(q - inside), wall.distance(inside), 1e-15);
    }
    EXPECT_GT(sagitta, 0);
  }
}

// The hinted distance (no k-d tree search, no allocation) against the plain one and against
// brute force over every triangle: the same minimum whatever the hint (none, a random triangle,
// the last point's), and the triangle it names realises it.
TEST(WallMeshDistance, HintedQueryGivesThePlainDistanceAndItsTriangle) {
  const WallMesh wall(make_pan(0.28, 0.07, 64, 8));
  const TriangleMesh& m = wall.mesh();
  const uint32_t nt = static_cast<uint32_t>(wall.triangle_count());
  auto triangle_distance = [&](const Vec3& p, uint32_t t) {
    const auto& tri = m.triangles[t];
    uint8_t f;
    return norm(p - closest_point_on_triangle(p, m.vertices[tri[0]], m.vertices[tri[1]],
                                              m.vertices[tri[2]], &f));
  };
  Rng rng{11};
  int stale = 0;
  uint32_t previous = 0xffffffffu;  // the last point's closest triangle
  for (int i = 0; i < 600; ++i) {
    const Vec3 p{0.34 * (rng.next() - 0.5), 0.34 * (rng.next() - 0.5), 0.12 * rng.next() - 0.02};
    const double plain = wall.distance(p);
    double brute = INFINITY;
    for (uint32_t t = 0; t < nt; ++t) brute = std::min(brute, triangle_distance(p, t));
    for (uint32_t hint : {0xffffffffu, static_cast<uint32_t>(rng.next() * nt), previous}) {
      uint32_t t = hint;
      const double d = wall.distance(p, &t);
      ASSERT_LT(t, nt) << i;
      EXPECT_EQ(d, plain) << i << " hint " << hint;
      EXPECT_NEAR(d, brute, 1e-15) << i;
      EXPECT_NEAR(triangle_distance(p, t), d, 1e-15) << i << " triangle " << t;
      stale += hint != 0xffffffffu && hint != t;
    }
    wall.distance(p, &previous);
  }
  EXPECT_GT(stale, 500);  // most hints were not the answer, so the traversal had to improve on them
}

TEST(WallMeshDistance, TrianglesNearMatchesBruteForce) {
  const WallMesh wall(make_pan(0.28, 0.07, 64, 8));
  const TriangleMesh& m = wall.mesh();
  Rng rng{7};
  std::vector<uint32_t> near, brute;
  for (int i = 0; i < 200; ++i) {
    const Vec3 p{0.32 * (rng.next() - 0.5), 0.32 * (rng.next() - 0.5), 0.09 * rng.next() - 0.01};
    const double range = 0.03 * rng.next();
    wall.triangles_near(p, range, near);
    brute.clear();
    for (uint32_t t = 0; t < m.triangles.size(); ++t) {
      uint8_t f;
      const auto& tri = m.triangles[t];
      const Vec3 q = closest_point_on_triangle(p, m.vertices[tri[0]], m.vertices[tri[1]],
                                               m.vertices[tri[2]], &f);
      if (norm2(p - q) <= range * range) brute.push_back(t);
    }
    EXPECT_EQ(near, brute) << i;
  }
}

// sphere_contacts skips the candidates coplanar with a face contact it has found; the contacts
// must not depend on the order of the candidates (nearest first lets it skip the most, ascending
// and descending ids let it skip less or nothing). Spheres of 1-8 mm around random points of the
// fine paper pan (bottom, corner, rim, rim top), some overlapping deeply or tunnelled.
TEST(WallMeshContacts, SameContactsWhateverTheCandidateOrder) {
  const WallMesh wall(make_pan(0.28, 0.07, 256, 24, 8));
  Rng rng{11};
  int with_contacts = 0, multi = 0;
  std::vector<uint32_t> nearest, ascending;
  for (int i = 0; i < 3000; ++i) {
    const Vec3 p{0.3 * (rng.next() - 0.5), 0.3 * (rng.next() - 0.5), 0.08 * rng.next()};
    const double r = 0.001 + 0.007 * rng.next();
    const Vec3 u = normalized(Vec3{rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5});
    const Vec3 c = wall.closest_point(p) + (1.2 * r * rng.next()) * u;
    const double range = 2 * r + wall.backside_margin();
    wall.triangles_near(c, range, nearest, /*nearest_first=*/true);
    wall.triangles_near(c, range, ascending);
    std::vector<uint32_t> descending(ascending.rbegin(), ascending.rend());
    ASSERT_EQ(nearest.size(), ascending.size());
    WallContact a[8], b[8], d[8];
    const int na = wall.sphere_contacts(c, r, nearest.data(), nearest.size(), a, 8);
    const int nb = wall.sphere_contacts(c, r, ascending.data(), ascending.size(), b, 8);
    const int nd = wall.sphere_contacts(c, r, descending.data(), descending.size(), d, 8);
    ASSERT_EQ(na, nb) << i;
    ASSERT_EQ(na, nd) << i;
    for (int k = 0; k < na; ++k) {
      EXPECT_EQ(a[k].triangle, b[k].triangle) << i;
      EXPECT_EQ(a[k].triangle, d[k].triangle) << i;
      expect_same_contact(a[k], b[k], "nearest first vs ascending");
      expect_same_contact(a[k], d[k], "nearest first vs descending");
    }
    with_contacts += na > 0;
    multi += na > 1;
  }
  // The sample must exercise the skip: contacts on most spheres, corners among them.
  EXPECT_GT(with_contacts, 1500);
  EXPECT_GT(multi, 20);
  std::printf("[ sample ] %d of 3000 spheres with contacts, %d with several\n", with_contacts,
              multi);
}

TEST(WallMeshDistance, ConcurrentQueriesAgreeWithSerial) {
  const WallMesh wall(make_pan(0.28, 0.07, 64, 8));
  const int n = 2000;
  std::vector<Vec3> pts(n);
  Rng rng{11};
  for (auto& p : pts) p = {0.3 * (rng.next() - 0.5), 0.3 * (rng.next() - 0.5), 0.08 * rng.next()};
  std::vector<double> serial(n), parallel(n), ov_serial(n), ov_parallel(n);
  auto overlap_sum = [&](const Vec3& p) {
    double s = 0;
    for (const auto& c : contacts(wall, p, 0.008)) s += c.overlap;
    return s;
  };
  for (int i = 0; i < n; ++i) serial[i] = wall.distance(pts[i]), ov_serial[i] = overlap_sum(pts[i]);
#pragma omp parallel for num_threads(4) schedule(dynamic, 16)
  for (int i = 0; i < n; ++i)
    parallel[i] = wall.distance(pts[i]), ov_parallel[i] = overlap_sum(pts[i]);
  EXPECT_EQ(serial, parallel);
  EXPECT_EQ(ov_serial, ov_parallel);
}

// ---- sphere contacts on a flat plate: one contact, whatever the triangulation ----

class PlateContacts : public ::testing::Test {
 protected:
  WallMesh coarse{make_plate(0.2, 1)};  // 2 triangles, diagonal through (0, 0)
  WallMesh fine{make_plate(0.2, 10)};   // 200 triangles, 6 around each interior vertex
  const double r = 0.005;

  // The flat-wall answer: overlap r - z, normal +z, point below the centre.
  void check(const Vec3& c, const char* what) {
    const auto a = contacts(coarse, c, r), b = contacts(fine, c, r);
    ASSERT_EQ(a.size(), 1u) << what;
    ASSERT_EQ(b.size(), 1u) << what;
    // In front (c.z > 0): r - c.z; behind (tunnelled, c.z < 0): r + |c.z|, the same formula.
    const WallContact ref{{c.x, c.y, 0}, {0, 0, 1}, r - c.z, 0, 0};
    expect_same_contact(a[0], ref, what);
    expect_same_contact(b[0], ref, what);
    // All triangles as candidates (no range pre-filter) must give the same contact.
    std::vector<uint32_t> all(fine.triangle_count());
    for (uint32_t t = 0; t < all.size(); ++t) all[t] = t;
    WallContact out[8];
    ASSERT_EQ(fine.sphere_contacts(c, r, all.data(), all.size(), out, 8), 1) << what;
    expect_same_contact(out[0], ref, what);
  }
};

TEST_F(PlateContacts, OverFace) { check({0.013, 0.007, 0.004}, "face"); }

TEST_F(PlateContacts, OverSixTriangleVertex) {
  // (0, 0) is an interior vertex of the fine plate (6 triangles) and on the coarse diagonal.
  const Vec3 v = fine.mesh().vertices[5 * 11 + 5];
  ASSERT_EQ(v, Vec3(0, 0, 0));
  check({v.x, v.y, 0.004}, "vertex");
  check({v.x, v.y, 0.0001}, "vertex, deep");
}

TEST_F(PlateContacts, OverEdgeAndNearEdge) {
  const Vec3 v = fine.mesh().vertices[3 * 11 + 3];  // grid edges x = v.x, y = v.y, diagonal
  check({v.x, v.y + 0.007, 0.004}, "over grid edge");
  check({v.x + 0.007, v.y + 0.007, 0.0045}, "over diagonal edge");
  check({v.x + 1e-9, v.y + 0.007, 0.004}, "near edge");
  check({v.x - 1e-9, v.y + 0.007, 0.004}, "near edge, other side");
  check({v.x + 1e-12, v.y + 1e-12, 0.004}, "near vertex");
}

TEST_F(PlateContacts, TunnelledCentreIsPushedBack) {
  check({0.013, 0.007, -0.002}, "behind face");
  const Vec3 v = fine.mesh().vertices[5 * 11 + 5];
  check({v.x, v.y, -0.003}, "behind vertex");
  const auto c = contacts(fine, {0.013, 0.007, -0.002}, r);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_GT(c[0].overlap, r);
  EXPECT_EQ(c[0].normal, Vec3(0, 0, 1));
  // Deeper than radius + margin: out of reach.
  EXPECT_TRUE(contacts(fine, {0.013, 0.007, -(r + fine.backside_margin() + 1e-4)}, r).empty());
  // Beyond the plate's edge (open boundary) there is no back side to push through.
  EXPECT_TRUE(contacts(fine, {0.1 + 0.004, 0.0, -0.001}, r).size() <= 1u);
}

TEST_F(PlateContacts, NoContactWhenApart) {
  EXPECT_TRUE(contacts(fine, {0.01, 0.01, r + 1e-9}, r).empty());
}

TEST(PanContacts, BottomIndependentOfTessellation) {
  const WallMesh coarse(make_pan(0.28, 0.07, 64, 8)), fine(make_pan(0.28, 0.07, 256, 24, 8));
  Rng rng{3};
  for (int i = 0; i < 200; ++i) {
    const double a = 2 * kPi * rng.next(), rr = 0.12 * std::sqrt(rng.next());
    const Vec3 c{rr * std::cos(a), rr * std::sin(a), 0.0045 * rng.next()};
    const auto x = contacts(coarse, c, 0.005), y = contacts(fine, c, 0.005);
    ASSERT_EQ(x.size(), 1u) << i;
    ASSERT_EQ(y.size(), 1u) << i;
    expect_same_contact(x[0], y[0], "pan bottom");
    EXPECT_EQ(x[0].normal, Vec3(0, 0, 1));
  }
}

TEST(PanContacts, ConcaveCornerGivesTwoContacts) {
  const int n = 64;
  const WallMesh wall(make_pan(0.28, 0.07, n, 8));
  const double a = 2 * kPi * 10.5 / n, rf = 0.14 * std::cos(kPi / n);  // mid-facet
  const Vec3 dir{std::cos(a), std::sin(a), 0};
  const Vec3 c = (rf - 0.003) * dir + Vec3{0, 0, 0.004};
  const auto got = contacts(wall, c, 0.005);
  ASSERT_EQ(got.size(), 2u);
  const WallContact& bottom = got[0].normal.z > 0.5 ? got[0] : got[1];
  const WallContact& rim = got[0].normal.z > 0.5 ? got[1] : got[0];
  EXPECT_NEAR(bottom.overlap, 0.001, 1e-15);
  EXPECT_EQ(bottom.normal, Vec3(0, 0, 1));
  EXPECT_NEAR(rim.overlap, 0.002, 1e-12);
  EXPECT_NEAR(norm(rim.normal + dir), 0, 1e-12);
  // A closed box corner: three faces, three contacts.
  const WallMesh box(make_box(0.1, 0.1, 0.1, 4));
  const auto corner = contacts(box, {0.05 - 0.003, -0.05 + 0.002, 0.004}, 0.005);
  ASSERT_EQ(corner.size(), 3u);
  double sum = 0;
  for (const auto& k : corner) sum += k.overlap;
  EXPECT_NEAR(sum, 0.002 + 0.003 + 0.001, 1e-15);
}

TEST(PanContacts, CurvedRimGivesOneContactWithinSagitta) {
  for (int n : {64, 256}) {
    const WallMesh wall(make_pan(0.28, 0.07, n, n / 8));
    const double R = 0.14, r = 0.005, sagitta = R * (1 - std::cos(kPi / n));
    Rng rng{static_cast<uint64_t>(n) + 5};
    for (int i = 0; i < 300; ++i) {
      // Centre 1..4.5 mm from the smooth cylinder, away from the bottom and the rim top;
      // every tenth sphere sits exactly at a vertical facet edge (a concave 180 - 360/n edge).
      const double a = i % 10 == 0 ? 2 * kPi * (i / 10) / n : 2 * kPi * rng.next();
      const double gap = 0.001 + 0.0035 * rng.next(), z = 0.01 + 0.05 * rng.next();
      const Vec3 dir{std::cos(a), std::sin(a), 0};
      const auto got = contacts(wall, (R - gap) * dir + Vec3{0, 0, z}, r);
      ASSERT_EQ(got.size(), 1u) << n << " " << i;
      EXPECT_NEAR(got[0].overlap, r - gap, sagitta) << n << " " << i;
      EXPECT_GT(-dot(got[0].normal, dir), std::cos(kPi / n) - 1e-12);
    }
  }
  // With the smooth-surface rule off, a sphere at a facet edge touches both facets.
  WallMeshOptions sharp;
  sharp.smooth_angle_deg = 0;
  const WallMesh wall(make_pan(0.28, 0.07, 64, 8), sharp);
  EXPECT_EQ(contacts(wall, {0.14 - 0.003, 0, 0.03}, 0.005).size(), 2u);
}

TEST(PanContacts, ConvexRimTopGivesOneContact) {
  const int n = 64;
  const WallMesh wall(make_pan(0.28, 0.07, n, 8));
  const double a = 2 * kPi * 20.5 / n, rf = 0.14 * std::cos(kPi / n);
  const Vec3 dir{std::cos(a), std::sin(a), 0};
  const Vec3 edge = rf * dir + Vec3{0, 0, 0.07};  // midpoint of a rim-top edge
  for (const Vec3& off :
       {Vec3{0, 0, 0.003}, -0.002 * dir + Vec3{0, 0, 0.002}, 0.001 * dir + Vec3{0, 0, 0.002}}) {
    const auto got = contacts(wall, edge + off, 0.005);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_NEAR(got[0].overlap, 0.005 - norm(off), 1e-12);
    EXPECT_NEAR(norm(got[0].normal - normalized(off)), 0, 1e-9);
    EXPECT_NEAR(norm(got[0].point - edge), 0, 1e-12);
  }
  // Over a rim-top vertex as well.
  const Vec3 vtx = Vec3{0.14 * std::cos(2 * kPi * 20 / n), 0.14 * std::sin(2 * kPi * 20 / n), 0.07};
  const auto got = contacts(wall, vtx + Vec3{0, 0, 0.004}, 0.005);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_NEAR(got[0].overlap, 0.001, 1e-12);
}

TEST(PanContacts, ConvexLipJunctionGivesOneContact) {
  const int n = 64;
  const WallMesh wall(make_flared_pan(0.28, 0.07, 0.02, 30, n, 8));
  const double a = 2 * kPi * 5.5 / n, rf = 0.14 * std::cos(kPi / n);
  const Vec3 dir{std::cos(a), std::sin(a), 0};
  const auto got = contacts(wall, (rf - 0.001) * dir + Vec3{0, 0, 0.072}, 0.005);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].feature, kFeatureFace);
  EXPECT_GT(got[0].point.z, 0.07) << "on the lip";
}

TEST(PanContacts, TunnelledThroughRimIsPushedInwards) {
  const int n = 64;
  const WallMesh wall(make_pan(0.28, 0.07, n, 8));
  const double a = 2 * kPi * 30.5 / n, rf = 0.14 * std::cos(kPi / n);
  const Vec3 dir{std::cos(a), std::sin(a), 0};
  const double r = 0.0005;  // 1 mm particle, 2 mm behind the rim
  const auto got = contacts(wall, (rf + 0.002) * dir + Vec3{0, 0, 0.03}, r);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_NEAR(got[0].overlap, r + 0.002, 1e-12);
  EXPECT_GT(got[0].overlap, r);
  EXPECT_NEAR(norm(got[0].normal + dir), 0, 1e-12) << "normal points into the pan";
  // Behind a vertical edge between two rim facets (outside the facet prisms).
  const double av = 2 * kPi * 31 / n;
  const Vec3 dv{std::cos(av), std::sin(av), 0};
  const auto at_edge = contacts(wall, (0.14 + 0.002) * dv + Vec3{0, 0, 0.03}, r);
  ASSERT_EQ(at_edge.size(), 1u);
  EXPECT_NEAR(at_edge[0].overlap, r + 0.002, 1e-12);
  EXPECT_NEAR(norm(at_edge[0].normal + dv), 0, 1e-12);
  // Through the bottom.
  const auto below = contacts(wall, {0.05, 0.02, -0.001}, r);
  ASSERT_EQ(below.size(), 1u);
  EXPECT_NEAR(below[0].overlap, r + 0.001, 1e-15);
  EXPECT_EQ(below[0].normal, Vec3(0, 0, 1));
}

TEST(PanContacts, MaxOutIsRespected) {
  const WallMesh box(make_box(0.1, 0.1, 0.1, 4));
  const Vec3 c{0.05 - 0.003, -0.05 + 0.002, 0.004};
  std::vector<uint32_t> near;
  box.triangles_near(c, 0.01, near);
  WallContact out[2];
  EXPECT_EQ(box.sphere_contacts(c, 0.005, near.data(), near.size(), out, 2), 2);
  EXPECT_EQ(box.sphere_contacts(c, 0.005, near.data(), near.size(), out, 0), 0);
}

// ---- clearance: how far a sphere may move before its candidates could give a contact ----

// On a flat face the clearance is the exact gap to contact: in front, the plane distance minus
// the radius; behind, the depth beyond the back-side reach. A contact gives 0.
TEST_F(PlateContacts, ClearanceIsTheGapOnAFlatFace) {
  std::vector<uint32_t> all(fine.triangle_count());
  for (uint32_t t = 0; t < all.size(); ++t) all[t] = t;
  WallContact out[8];
  const double reach = r + fine.backside_margin();
  for (double z : {r + 1e-6, r + 0.003, 0.05}) {
    double clear = -1;
    ASSERT_EQ(fine.sphere_contacts({0.013, 0.007, z}, r, all.data(), all.size(), out, 8, &clear),
              0);
    EXPECT_NEAR(clear, z - r, 1e-15) << z;
  }
  double clear = -1;
  ASSERT_EQ(fine.sphere_contacts({0.013, 0.007, -(reach + 0.002)}, r, all.data(), all.size(), out,
                                 8, &clear),
            0);
  EXPECT_NEAR(clear, 0.002, 1e-15);
  ASSERT_EQ(fine.sphere_contacts({0.013, 0.007, 0.004}, r, all.data(), all.size(), out, 8, &clear),
            1);
  EXPECT_EQ(clear, 0.0);
}

// The candidates the wall stage keeps for a sphere (c, r): within 2 r + skin (2 mm) + the
// back-side margin, nearest first.
std::vector<uint32_t> stage_candidates(const WallMesh& wall, const Vec3& c, double r) {
  std::vector<uint32_t> near;
  wall.triangles_near(c, 2 * r + 0.002 + wall.backside_margin(), near, true);
  return near;
}

// Against the pan's curved rim, edges and vertices: every move shorter than the clearance
// (random directions, also straight at the nearest point of the mesh) keeps the same candidates
// free of contact, for the range the wall stage uses (candidates within 2 r + skin).
TEST(PanContacts, MovesWithinTheClearanceGiveNoContact) {
  const WallMesh wall(make_pan(0.28, 0.07, 48, 6));
  Rng rng{11};
  int sampled = 0, moves = 0;
  for (int i = 0; i < 4000; ++i) {
    const double r = 0.0005 + 0.0075 * rng.next();
    const double a = 2 * kPi * rng.next(), rho = 0.16 * std::sqrt(rng.next());
    const Vec3 c{rho * std::cos(a), rho * std::sin(a), -0.01 + 0.09 * rng.next()};
    const std::vector<uint32_t> near = stage_candidates(wall, c, r);
    if (near.empty()) continue;
    WallContact out[8];
    double clear = -1;
    if (wall.sphere_contacts(c, r, near.data(), near.size(), out, 8, &clear) > 0) {
      EXPECT_EQ(clear, 0.0) << i;
      continue;
    }
    if (!(clear > 0)) continue;
    ++sampled;
    const Vec3 to_mesh = wall.closest_point(c) - c;
    for (int k = 0; k < 20; ++k) {
      Vec3 dir = k == 0 ? to_mesh : Vec3{rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5};
      dir = normalized(dir);
      const Vec3 moved = c + (0.999 * clear * (k == 0 ? 1.0 : rng.next())) * dir;
      ASSERT_EQ(wall.sphere_contacts(moved, r, near.data(), near.size(), out, 8), 0)
          << "sample " << i << " move " << k << " clearance " << clear;
      ++moves;
    }
  }
  std::printf("[ mesh ] %d clear spheres, %d moves within their clearance\n", sampled, moves);
  EXPECT_GT(sampled, 300);
}

// The single-face promise (SingleFaceBound): a sphere whose one contact is a front face contact
// and whose other candidates stay out of reach gets, for every move shorter than the margin
// that face_contact accepts (random directions, also straight into the face and in its plane),
// exactly that contact again, bit for bit what face_contact computes; and face_contact refuses
// where the sphere has let go of the face. Also checked at the touching threshold: a move out
// along the normal to 2 nm short of letting go is accepted, 1 nm beyond refused.
TEST(PanContacts, MovesWithinTheFaceMarginGiveTheSameFaceContact) {
  const WallMesh wall(make_pan(0.28, 0.07, 48, 6));
  Rng rng{12};
  int promised = 0, moves = 0, refused = 0, thresholds = 0;
  for (int i = 0; i < 4000; ++i) {
    const double r = 0.0005 + 0.0075 * rng.next();
    const double a = 2 * kPi * rng.next(), rho = 0.145 * std::sqrt(rng.next());
    // On the bottom (z = 0) or on the rim (rho = 0.14), overlapping by up to a fifth of r.
    const bool rim = rng.next() < 0.3;
    const double depth = 0.2 * r * rng.next();
    const Vec3 c = rim ? Vec3{(0.14 - r + depth) * std::cos(a), (0.14 - r + depth) * std::sin(a),
                              0.06 * rng.next()}
                       : Vec3{rho * std::cos(a), rho * std::sin(a), r - depth};
    const std::vector<uint32_t> near = stage_candidates(wall, c, r);
    WallContact out[8];
    SingleFaceBound face;
    const int n = wall.sphere_contacts(c, r, near.data(), near.size(), out, 8, nullptr, &face);
    if (face.triangle == SingleFaceBound::kNoTriangle) continue;
    ASSERT_EQ(n, 1) << i;
    ASSERT_EQ(out[0].feature, kFeatureFace) << i;
    ASSERT_GT(face.margin, 0) << i;
    ++promised;
    const Vec3 nrm = wall.normal(face.triangle);
    auto check = [&](const Vec3& moved, const char* what) {
      WallContact again[8], alone;
      const int got = wall.sphere_contacts(moved, r, near.data(), near.size(), again, 8);
      if (!wall.face_contact(moved, r, face.triangle, &alone)) {
        ++refused;
        EXPECT_TRUE(got == 0 || again[0].feature != kFeatureFace || again[0].behind)
            << what << ", sample " << i;
        return false;
      }
      ++moves;
      EXPECT_EQ(got, 1) << what << ", sample " << i << " margin " << face.margin;
      EXPECT_EQ(again[0].triangle, face.triangle) << what;
      EXPECT_EQ(again[0].feature, kFeatureFace) << what;
      EXPECT_FALSE(again[0].behind) << what;
      EXPECT_EQ(again[0].overlap, alone.overlap) << what;
      EXPECT_EQ(again[0].point, alone.point) << what;
      EXPECT_EQ(again[0].normal, alone.normal) << what;
      return true;
    };
    for (int k = 0; k < 20; ++k) {
      Vec3 dir = {rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5};
      if (k == 0) dir = -nrm;                       // into the face
      if (k == 1) dir = dir - dot(dir, nrm) * nrm;  // in its plane
      dir = normalized(dir);
      check(c + (0.999 * face.margin * (k < 2 ? 1.0 : rng.next())) * dir, "move");
    }
    if (out[0].overlap + 1e-9 < 0.999 * face.margin) {
      ++thresholds;
      EXPECT_TRUE(check(c + (out[0].overlap - 2e-9) * nrm, "2 nm short of letting go"));
      EXPECT_FALSE(check(c + (out[0].overlap + 1e-9) * nrm, "1 nm beyond"));
    }
  }
  std::printf(
      "[ mesh ] %d single-face contacts: %d moves within their margin taken, %d refused; "
      "%d threshold checks\n",
      promised, moves, refused, thresholds);
  EXPECT_GT(promised, 1000);
  EXPECT_GT(moves, 10 * promised);
  EXPECT_GT(thresholds, 500);
}

TEST(WallMeshErrors, EmptyMeshThrows) {
  EXPECT_THROW(WallMesh(TriangleMesh{}), MeshError);
  WallMeshOptions bad;
  bad.smooth_angle_deg = 95;
  EXPECT_THROW(WallMesh(make_plate(0.1, 1), bad), MeshError);
}

}  // namespace
}  // namespace pellet
