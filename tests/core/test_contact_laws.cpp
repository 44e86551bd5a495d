// The contact law's pieces against their closed forms (core/contact_laws.hpp): the tangential
// spring turned into a new tangent plane keeps its length and lies in the plane, by the series
// for small turns and by the square root for large ones; the contact velocity from the lever
// arms times the normal equals the one from the centre-to-centre vector scaled as the stepper
// passes it; and the law in SIMD lanes (V4, the pair loop's) gives the Vec3 law's numbers bit
// for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "core/contact_laws.hpp"
#include "core/vec4.hpp"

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

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z);
}

TEST(V4, ArithmeticIsBitIdenticalToVec3) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  auto any = [&] { return Vec3{u(rng), u(rng) * 1e-3, u(rng) * 1e5}; };
  for (int k = 0; k < 1000; ++k) {
    const Vec3 a = any(), b = any();
    const double s = u(rng);
    const V4 A = V4::of(a), B = V4::of(b);
    ASSERT_TRUE(same_bits((A + B).vec3(), a + b));
    ASSERT_TRUE(same_bits((A - B).vec3(), a - b));
    ASSERT_TRUE(same_bits((-A).vec3(), -a));
    ASSERT_TRUE(same_bits((s * A).vec3(), s * a));
    ASSERT_TRUE(same_bits((A * s).vec3(), a * s));
    ASSERT_TRUE(same_bits(dot(A, B), dot(a, b)));
    ASSERT_TRUE(same_bits(norm2(A), norm2(a)));
    ASSERT_TRUE(same_bits(cross(A, B).vec3(), cross(a, b)));
    ASSERT_TRUE(same_bits(select(k % 2 == 0, A, B).vec3(), k % 2 == 0 ? a : b));
  }
  // select passes the chosen value through untouched, signed zeros and NaNs included.
  const Vec3 odd{-0.0, std::nan(""), -INFINITY}, even{0.0, 1e-310, 2.0};
  ASSERT_TRUE(same_bits(select(true, V4::of(odd), V4::of(even)).vec3(), odd));
  ASSERT_TRUE(same_bits(select(false, V4::of(odd), V4::of(even)).vec3(), even));
  ASSERT_TRUE(same_bits(select(true, odd, even), odd));
  ASSERT_TRUE(same_bits(select(false, odd, even), even));
}

// The law over random contacts (first steps, sticking and sliding, small and large turns of the
// spring) in Vec3 and in V4: the same force, tangential force and spring, bit for bit.
TEST(V4, SpringDashpotIsBitIdenticalToVec3) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  const law::PairMaterial m = law::make_material(1000, 2000.0 / 7.0, 0.1, 0.484);
  int slipped = 0, first = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 n = normalized(Vec3{u(rng), u(rng), u(rng)});
    const Vec3 vc{u(rng), u(rng), u(rng)}, vc_t = vc + Vec3{1e-3 * u(rng), 0, 1e-3 * u(rng)};
    // Springs of a few um, nearly in the tangent plane (the series turns them) or anywhere
    // (the square root does).
    const Vec3 r{u(rng), u(rng), u(rng)};
    const double off_plane = k % 2 ? 0.005 : 1.0;
    const Vec3 xi0 = 3e-6 * (r - (1 - off_plane) * dot(r, n) * n);
    const double delta = 1e-6 * (1 + u(rng)), mstar = 1e-6 * (1.5 + u(rng));
    const bool first_step = k % 5 == 0;
    Vec3 xi = xi0;
    V4 xi4 = V4::of(xi0);
    const law::ContactForce c =
        law::spring_dashpot(m, mstar, n, delta, vc, vc_t, 1e-6, xi, first_step);
    const law::ContactForceT<V4> c4 = law::spring_dashpot(m, mstar, V4::of(n), delta, V4::of(vc),
                                                          V4::of(vc_t), 1e-6, xi4, first_step);
    ASSERT_TRUE(same_bits(c.force, c4.force.vec3())) << k;
    ASSERT_TRUE(same_bits(c.ft, c4.ft.vec3())) << k;
    ASSERT_TRUE(same_bits(c.fn, c4.fn)) << k;
    ASSERT_TRUE(same_bits(xi, xi4.vec3())) << k;
    slipped += norm2(c.ft) >= 0.99 * (m.mu * c.fn) * (m.mu * c.fn);
    first += first_step && dot(vc, n) < 0;  // the onset weighting applies
  }
  // The law's slip and stick branches and its onset weighting were all taken.
  EXPECT_GT(slipped, 100);
  EXPECT_LT(slipped, 3900);
  EXPECT_GT(first, 100);
}

}  // namespace
}  // namespace pellet
