// The contact law's pieces against their closed forms (core/contact_laws.hpp): the tangential
// spring turned into a new tangent plane keeps its length and lies in the plane, by the series
// for small turns and by the square root for large ones; the contact velocity from the lever
// arms times the normal equals the one from the centre-to-centre vector scaled as the stepper
// passes it.
#include <gtest/gtest.h>

#include <cmath>

#include "core/contact_laws.hpp"

namespace pellet {
namespace {

// The spring after one law call with no tangential velocity (so it only turns), against
// p |xi| / |p| with p = xi - (xi.n) n computed here in long double.
void expect_spring_turned_exactly(double angle) {
  law::PairMaterial m = law::make_material(1000, 2000.0 / 7.0, 0.5, /*mu=*/1e9);
  const Vec3 xi0{3e-6, 0, 0};  // in the plane z = 0, the tangent plane of n = z
  // The new normal tilted by `angle` towards the spring.
  const Vec3 n{std::sin(angle), 0, std::cos(angle)};
  Vec3 xi = xi0;
  law::spring_dashpot(m, 1e-6, n, 1e-6, Vec3{}, Vec3{}, 1e-6, xi);
  const long double c = (long double)xi0.x * n.x;
  const long double px = xi0.x - c * n.x, pz = -c * n.z;
  const long double scale = 3e-6L / std::sqrt(px * px + pz * pz);
  const double ex = double(px * scale), ez = double(pz * scale);
  // A few roundings of a length-3e-6 vector, amplified by the rescale 1 / cos(angle).
  const double tol = 4e-16 * norm(xi0) / std::cos(angle);
  EXPECT_NEAR(xi.x, ex, tol) << "angle " << angle;
  EXPECT_NEAR(xi.y, 0.0, tol);
  EXPECT_NEAR(xi.z, ez, tol) << "angle " << angle;
  EXPECT_NEAR(norm(xi), norm(xi0), tol) << "angle " << angle;
  EXPECT_NEAR(dot(xi, n), 0.0, tol) << "angle " << angle;
}

TEST(SpringTurn, SmallTurnsBySeriesKeepLengthAndPlane) {
  // u = sin^2(angle): 1e-12 .. just under the series' limit 1e-4.
  for (double angle : {1e-6, 1e-4, 1e-3, 5e-3, 9.9e-3}) expect_spring_turned_exactly(angle);
}

TEST(SpringTurn, LargeTurnsByRootKeepLengthAndPlane) {
  for (double angle : {1.01e-2, 0.1, 0.7, 1.5}) expect_spring_turned_exactly(angle);
}

TEST(SpringTurn, SpringAlongTheNewNormalIsDropped) {
  law::PairMaterial m = law::make_material(1000, 2000.0 / 7.0, 0.5, 1e9);
  Vec3 xi{0, 0, 2e-6};
  law::spring_dashpot(m, 1e-6, Vec3{0, 0, 1}, 1e-6, Vec3{}, Vec3{}, 1e-6, xi);
  EXPECT_EQ(norm(xi), 0.0);
}

TEST(ContactVelocity, LeverArmsTimesNormalEqualScaledCentreVector) {
  const Vec3 vi{0.1, -0.2, 0.3}, wi{5, 1, -2}, vj{-0.05, 0.02, 0.1}, wj{-3, 4, 0.5};
  const double ri = 1e-3, rj = 4e-3;
  const Vec3 d{2.1e-3, -3.3e-3, 1.2e-3};  // x_i - x_j, overlapping (|d| < ri + rj)
  const double dist = norm(d), rs = ri + rj;
  const Vec3 n = (1.0 / dist) * d;
  // Lever arms a = dist R / (R_i + R_j) along n, as in law::contact_velocity's comment.
  const Vec3 a = law::contact_velocity(vi, wi, dist * ri / rs, vj, wj, dist * rj / rs, n);
  const Vec3 b = law::contact_velocity(vi, wi, ri / rs, vj, wj, rj / rs, d);
  EXPECT_NEAR(norm(a - b), 0.0, 1e-15 * norm(a));
  // Independently: v_i - v_j - w_i x (a_i n) - w_j x (a_j n) written out.
  const Vec3 ai = (dist * ri / rs) * n, aj = (dist * rj / rs) * n;
  const Vec3 expect = vi - vj - cross(wi, ai) - cross(wj, aj);
  EXPECT_NEAR(norm(b - expect), 0.0, 1e-15 * norm(expect));
}

}  // namespace
}  // namespace pellet
