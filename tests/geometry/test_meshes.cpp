// Shipped meshes (geometry/meshes) against golden values, and the generators against analytic
// areas and the orientation convention.
//
// The golden numbers were computed once from the checked-in files: a change of a mesh file, of
// the generators or of the reader shows up here. Regenerate the meshes with the commands in
// geometry/README.md and update these values only on purpose.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "geometry/mesh_generators.hpp"
#include "geometry/mesh_topology.hpp"
#include "geometry/stl.hpp"

namespace pellet {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string shipped(const std::string& name) {
  return std::string(PELLET_SOURCE_DIR) + "/geometry/meshes/" + name;
}

// Area of a pan whose circles are inscribed n-gons: bottom polygon + n rim rectangles.
double polygon_pan_area(double radius, double height, int n) {
  return 0.5 * n * radius * radius * std::sin(2 * kPi / n) +
         n * 2 * radius * std::sin(kPi / n) * height;
}

struct Golden {
  const char* file;
  size_t vertices, triangles;
  double area;      // m^2, golden (from the file)
  double analytic;  // m^2, smooth shape
  double tess_tol;  // allowed |area - analytic| from the tessellation
  Vec3 lo, hi;      // bounding box (float32 coordinates)
  size_t loops;     // open-edge loops
  size_t loop_vertices;
  double loop_radius;  // 0: not circular
};

void PrintTo(const Golden& g, std::ostream* os) { *os << g.file; }

class ShippedMesh : public ::testing::TestWithParam<Golden> {};

TEST_P(ShippedMesh, MatchesGoldenValues) {
  const Golden& g = GetParam();
  MeshReport report;
  const TriangleMesh m = read_stl(shipped(g.file), 1.0, &report);
  EXPECT_EQ(m.vertices.size(), g.vertices);
  EXPECT_EQ(m.triangles.size(), g.triangles);
  EXPECT_EQ(report.flipped_triangles, 0u);
  EXPECT_FALSE(report.orientation_reversed);
  EXPECT_EQ(report.nonmanifold_edges, 0u);
  const double area = surface_area(m);
  EXPECT_NEAR(area, g.area, 1e-12 * g.area);
  EXPECT_NEAR(area, g.analytic, g.tess_tol) << "independent check against the smooth shape";
  const Aabb b = bounding_box(m);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(b.lo[k], g.lo[k], 1e-7) << k;
    EXPECT_NEAR(b.hi[k], g.hi[k], 1e-7) << k;
  }
  const auto loops = open_edge_loops(m);
  ASSERT_EQ(loops.size(), g.loops);
  if (g.loops) {
    EXPECT_EQ(loops[0].vertex_count, g.loop_vertices);
    EXPECT_EQ(loops[0].circular, g.loop_radius > 0);
    if (g.loop_radius > 0) {
      EXPECT_NEAR(loops[0].radius, g.loop_radius, 1e-7);
      EXPECT_NEAR(loops[0].centre.z, g.hi.z, 1e-7) << "the only open boundary is the rim top";
    }
  }
}

// Flared: bottom + rim + lip frustum with slant 0.02 / cos 30deg, smooth formula.
const double kLipTop = 0.14 + 0.02 * std::tan(30 * kPi / 180);
const double kFlaredSmooth = kPi * 0.14 * 0.14 + 2 * kPi * 0.14 * 0.07 +
                             kPi * (0.14 + kLipTop) * 0.02 / std::cos(30 * kPi / 180);
const double kSmoothPan = kPi * 0.14 * 0.14 + 2 * kPi * 0.14 * 0.07;
const double kSmoothDeep = kPi * 0.14 * 0.14 + 2 * kPi * 0.14 * 0.12;
// Inscribed n-gons lose at most a fraction (2 pi / n)^2 / 6 of the smooth area.
double tess(double smooth, int n) { return smooth * std::pow(2 * kPi / n, 2) / 6; }

INSTANTIATE_TEST_SUITE_P(Golden, ShippedMesh,
                         ::testing::Values(Golden{"pan_280x70_coarse.stl",
                                                  545,
                                                  1024,
                                                  0.1230268416218554,
                                                  kSmoothPan,
                                                  tess(kSmoothPan, 64),
                                                  {-0.14, -0.14, 0},
                                                  {0.14, 0.14, 0.07},
                                                  1,
                                                  64,
                                                  0.14},
                                           Golden{"pan_280x70_fine.stl",
                                                  5249,
                                                  10240,
                                                  0.12314270441548511,
                                                  kSmoothPan,
                                                  tess(kSmoothPan, 256),
                                                  {-0.14, -0.14, 0},
                                                  {0.14, 0.14, 0.07},
                                                  1,
                                                  256,
                                                  0.14},
                                           Golden{"pan_280x70_flared.stl",
                                                  2113,
                                                  4096,
                                                  0.14426812151795027,
                                                  kFlaredSmooth,
                                                  tess(kFlaredSmooth, 128),
                                                  {-kLipTop, -kLipTop, 0},
                                                  {kLipTop, kLipTop, 0.09},
                                                  1,
                                                  128,
                                                  kLipTop},
                                           Golden{"pan_280x120_deep.stl",
                                                  2369,
                                                  4608,
                                                  0.16709740336382214,
                                                  kSmoothDeep,
                                                  tess(kSmoothDeep, 128),
                                                  {-0.14, -0.14, 0},
                                                  {0.14, 0.14, 0.12},
                                                  1,
                                                  128,
                                                  0.14},
                                           Golden{"plate_200_div10.stl",
                                                  121,
                                                  200,
                                                  0.040000001192092896,
                                                  0.04,
                                                  1e-7,
                                                  {-0.1, -0.1, 0},
                                                  {0.1, 0.1, 0},
                                                  1,
                                                  40,
                                                  0},
                                           Golden{"box_100_div4.stl",
                                                  98,
                                                  192,
                                                  0.060000001788139343,
                                                  0.06,
                                                  1e-7,
                                                  {-0.05, -0.05, 0},
                                                  {0.05, 0.05, 0.1},
                                                  0,
                                                  0,
                                                  0}),
                         [](const ::testing::TestParamInfo<Golden>& info) {
                           std::string s = info.param.file;
                           s = s.substr(0, s.find('.'));
                           return s;
                         });

TEST(Generators, PanAreaAndTessellationError) {
  for (int n : {16, 64, 256}) {
    const TriangleMesh pan = make_pan(0.28, 0.07, n, n / 8);
    EXPECT_NEAR(surface_area(pan), polygon_pan_area(0.14, 0.07, n), 1e-12);
    // The polygon falls short of the circle by O((pi / n)^2).
    const double deficit = kSmoothPan - surface_area(pan);
    EXPECT_GT(deficit, 0);
    EXPECT_LT(deficit, kSmoothPan * std::pow(kPi / n, 2) / 2);
  }
}

TEST(Generators, PanNormalsPointIntoThePan) {
  const TriangleMesh pan = make_pan(0.28, 0.07, 48, 6);
  for (size_t t = 0; t < pan.triangles.size(); ++t) {
    const auto& tri = pan.triangles[t];
    const Vec3 c = (pan.vertices[tri[0]] + pan.vertices[tri[1]] + pan.vertices[tri[2]]) / 3;
    const Vec3 n = triangle_normal(pan, t);
    if (c.z == 0) {
      EXPECT_NEAR(n.z, 1, 1e-15) << t;
    } else {
      EXPECT_LT(dot(n, Vec3{c.x, c.y, 0}), 0) << "rim normal towards the axis " << t;
      EXPECT_NEAR(n.z, 0, 1e-12) << t;
    }
  }
}

TEST(Generators, PanBottomHasNoSlivers) {
  const TriangleMesh pan = make_pan(0.28, 0.07, 256, 24, 8);
  double worst = 1e300;
  for (size_t t = 0; t < pan.triangles.size(); ++t) {
    const auto& tri = pan.triangles[t];
    const Vec3 &a = pan.vertices[tri[0]], &b = pan.vertices[tri[1]], &c = pan.vertices[tri[2]];
    if (a.z != 0 || b.z != 0 || c.z != 0) continue;
    // Quality 4 sqrt(3) area / sum of squared edges: 1 for an equilateral triangle.
    const double q =
        4 * std::sqrt(3.0) * triangle_area(pan, t) / (norm2(b - a) + norm2(c - b) + norm2(a - c));
    worst = std::min(worst, q);
  }
  EXPECT_GT(worst, 0.3);
}

TEST(Generators, PlateAndBox) {
  const TriangleMesh p1 = make_plate(0.2, 1);
  EXPECT_EQ(p1.triangles.size(), 2u);
  const TriangleMesh p = make_plate(0.2, 10);
  EXPECT_EQ(p.triangles.size(), 200u);
  for (size_t t = 0; t < p.triangles.size(); ++t) EXPECT_EQ(triangle_normal(p, t), Vec3(0, 0, 1));
  const MeshTopology topo = build_topology(p);
  uint32_t six = 0;
  for (size_t v = 0; v < p.vertices.size(); ++v)
    six += topo.vertex_tri_begin[v + 1] - topo.vertex_tri_begin[v] == 6;
  EXPECT_EQ(six, 81u) << "every interior vertex is shared by 6 triangles";
  const TriangleMesh box = make_box(0.1, 0.2, 0.3, 3);
  EXPECT_EQ(box.triangles.size(), 6u * 18);
  EXPECT_TRUE(open_edge_loops(box).empty());
  EXPECT_NEAR(signed_volume(box), -0.1 * 0.2 * 0.3, 1e-15) << "normals inwards";
  EXPECT_NEAR(surface_area(box), 2 * (0.02 + 0.03 + 0.06), 1e-15);
}

TEST(Generators, FlaredPanIsADifferentShape) {
  const TriangleMesh f = make_flared_pan(0.28, 0.07, 0.02, 30, 64, 8);
  const Aabb b = bounding_box(f);
  EXPECT_NEAR(b.hi.x, kLipTop, 1e-12);
  EXPECT_NEAR(b.hi.z, 0.09, 1e-12);
  const auto loops = open_edge_loops(f);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_NEAR(loops[0].radius, kLipTop, 1e-12);
  // Lip normals point inwards and up (towards the particles).
  for (size_t t = 0; t < f.triangles.size(); ++t) {
    const auto& tri = f.triangles[t];
    const Vec3 c = (f.vertices[tri[0]] + f.vertices[tri[1]] + f.vertices[tri[2]]) / 3;
    if (c.z <= 0.07) continue;
    const Vec3 n = triangle_normal(f, t);
    EXPECT_GT(n.z, 0.45) << t;
    EXPECT_LT(dot(n, Vec3{c.x, c.y, 0}), 0) << t;
  }
}

TEST(Generators, BadParametersThrow) {
  EXPECT_THROW(make_pan(0.28, 0.07, 3, 2), MeshError);
  EXPECT_THROW(make_pan(0.28, -1, 32, 2), MeshError);
  EXPECT_THROW(make_flared_pan(0.28, 0.07, 0.02, 85, 32, 2), MeshError);
  EXPECT_THROW(make_plate(0, 2), MeshError);
  EXPECT_THROW(make_box(1, 1, 1, 0), MeshError);
}

}  // namespace
}  // namespace pellet
