// ContainerInterior: the interior of open and closed meshes (inside tests against the shapes'
// own formulas) and its sampled volume against the exact volumes of the polygonal meshes.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/container_interior.hpp"
#include "geometry/mesh_generators.hpp"

namespace pellet {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Area of the regular n-gon of circumradius r, the cross-section of the generated meshes (m^2).
double polygon_area(double r, int n) { return 0.5 * n * r * r * std::sin(2 * kPi / n); }

// The sampled volume is a binomial count of `samples` points in the box below the top: four
// standard deviations of it.
double four_sigma(const ContainerInterior& in, double exact, int samples) {
  const Aabb& b = in.bounds();
  const double box = (b.hi.x - b.lo.x) * (b.hi.y - b.lo.y) * (in.top() - in.bottom());
  const double p = exact / box;
  return 4 * box * std::sqrt(p * (1 - p) / samples);
}

TEST(ContainerInterior, OpenPanIsTheCylinderBelowItsMouth) {
  const WallMesh pan(make_pan(0.28, 0.07, 64, 4));
  const ContainerInterior in(pan, false);
  EXPECT_DOUBLE_EQ(in.top(), 0.07);
  EXPECT_TRUE(in.contains({0, 0, 0.03}));
  EXPECT_TRUE(in.contains({0.139, 0, 0.03}));  // a vertex of the 64-gon lies at x = 0.14
  EXPECT_FALSE(in.contains({0.15, 0, 0.03}));
  EXPECT_FALSE(in.contains({0.1, 0.1, 0.03}));  // r = 0.141 between the vertices at 45 degrees
  EXPECT_FALSE(in.contains({0, 0, 0.071}));     // above the mouth
  EXPECT_FALSE(in.contains({0, 0, -0.001}));    // under the bottom
  EXPECT_TRUE(in.holds({0, 0, 0.005}, 0.004));
  EXPECT_FALSE(in.holds({0, 0, 0.005}, 0.006));  // reaches through the bottom
  EXPECT_FALSE(in.holds({0, 0, 0.066}, 0.005));  // out of the mouth
  const double area = polygon_area(0.14, 64);
  EXPECT_NEAR(in.volume(), area * 0.07, four_sigma(in, area * 0.07, 20000));
  // Half the volume lies below half the height; the order statistic's spread at q = 1/2.
  const double n_inside = in.volume() / (0.28 * 0.28 * 0.07 / 20000);
  EXPECT_NEAR(in.height_holding(area * 0.035), 0.035, 4 * 0.07 * std::sqrt(0.25 / n_inside));
  EXPECT_DOUBLE_EQ(in.height_holding(1.0), 0.07);  // more than the pan holds: its top
}

TEST(ContainerInterior, BucketWidensUpwards) {
  const double r0 = 0.03, r1 = 0.12, h = 0.12;
  const WallMesh bucket(make_bucket(2 * r0, 2 * r1, h, 48, 3));
  const ContainerInterior in(bucket, false);
  EXPECT_TRUE(in.contains({0.1, 0, 0.1}));     // the wall is at r = 0.1050 there
  EXPECT_FALSE(in.contains({0.1, 0, 0.08}));   // and at r = 0.09 here
  EXPECT_FALSE(in.contains({0.05, 0, 0.01}));  // beside the narrow bottom
  const double a0 = polygon_area(r0, 48), a1 = polygon_area(r1, 48);
  const double frustum = h / 3 * (a0 + a1 + std::sqrt(a0 * a1));
  EXPECT_NEAR(in.volume(), frustum, four_sigma(in, frustum, 20000));
}

TEST(ContainerInterior, ClosedSphereIsWhatItEncloses) {
  const TriangleMesh m = make_sphere(0.15, 48);
  const double exact = std::fabs(signed_volume(m));
  const WallMesh sphere(m);
  const ContainerInterior in(sphere, true);
  EXPECT_NEAR(in.top(), 0.15, 1e-12);
  EXPECT_TRUE(in.contains({0, 0, 0.075}));
  EXPECT_TRUE(in.contains({0, 0, 0.145}));     // under the top pole: a closed mesh has no mouth
  EXPECT_FALSE(in.contains({0.07, 0, 0.01}));  // beside the bottom pole
  EXPECT_FALSE(in.contains({0, 0, 0.151}));
  EXPECT_NEAR(exact, 4.0 / 3 * kPi * std::pow(0.075, 3), 0.01 * exact);  // the mesh is a sphere
  EXPECT_NEAR(in.volume(), exact, four_sigma(in, exact, 20000));
}

}  // namespace
}  // namespace pellet
