// Many-body cluster without gravity or walls: linear and angular momentum are conserved to
// round-off (pair forces are equal and opposite, lever arms sum to the centre distance), and
// with e = 1, mu = 0 the energy error is bounded and shrinks as dt^2 (velocity Verlet).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "helpers.hpp"

namespace pellet {
namespace {

System cluster(double e, double mu, double dt, unsigned seed) {
  law::PairMaterial mat = law::make_material(1000, 2.0 / 7.0 * 1000, e, mu, /*clamp=*/false);
  System s = testing::make_system(mat, dt, 2e-4);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const double radii[] = {0.004, 0.002, 0.001, 0.0005};
  // A loose random cloud that contracts towards its centre: many collisions.
  while (s.particles.size() < 120) {
    const double r = radii[s.particles.size() % 4];
    const Vec3 x{0.02 * u(rng), 0.02 * u(rng), 0.02 * u(rng)};
    bool free = true;
    for (size_t k = 0; k < s.particles.size(); ++k)
      if (norm(x - s.particles.x[k]) < r + s.particles.radius[k] + 1e-4) free = false;
    if (!free) continue;
    const Vec3 v = -20.0 * x + 0.1 * Vec3{u(rng), u(rng), u(rng)};
    s.particles.add(x, r, 2600, 0, v, {20 * u(rng), 20 * u(rng), 20 * u(rng)});
  }
  return s;
}

struct Totals {
  Vec3 momentum, angular;
  double energy, momentum_scale, angular_scale;
};

Totals totals(const System& s) {
  Totals t{};
  const ParticleStore& p = s.particles;
  for (size_t i = 0; i < p.size(); ++i) {
    const double I = 1.0 / p.inv_inertia[i];
    t.momentum += p.mass[i] * p.v[i];
    t.angular += p.mass[i] * cross(p.x[i], p.v[i]) + I * p.w[i];
    t.momentum_scale += p.mass[i] * norm(p.v[i]);
    t.angular_scale += p.mass[i] * norm(p.x[i]) * norm(p.v[i]) + I * norm(p.w[i]);
    t.energy += 0.5 * p.mass[i] * norm2(p.v[i]) + 0.5 * I * norm2(p.w[i]);
  }
  // Elastic energy of the normal springs (mu = 0 runs have no tangential springs).
  s.pairs.for_each_pair([&](uint32_t i, uint32_t j, uint32_t) {
    const double d = p.radius[i] + p.radius[j] - norm(p.x[i] - p.x[j]);
    if (d > 0) t.energy += 0.5 * 1000 * d * d;
  });
  return t;
}

TEST(Conservation, MomentumToRoundOffWithFrictionAndDamping) {
  System s = cluster(0.5, 0.5, 2e-6, 1);
  Stepper<NoCohesion> st;
  st.prime(s);
  const Totals a = totals(s);
  size_t contacts_seen = 0;
  for (int chunk = 0; chunk < 100; ++chunk) {  // 0.04 s: the cloud collapses and rebounds
    st.run(s, 200);
    for (uint8_t v : s.pairs.state) contacts_seen += (v & kTouching) ? 1 : 0;
  }
  const Totals b = totals(s);
  EXPECT_GT(contacts_seen, 200u) << "the test must exercise contacts";
  // Round-off: relative to the sum of magnitudes, a few hundred ulps accumulated over the run.
  EXPECT_LT(norm(b.momentum - a.momentum), 1e-12 * a.momentum_scale);
  EXPECT_LT(norm(b.angular - a.angular), 1e-12 * a.angular_scale);
}

// Largest relative energy deviation from the start over 0.02 s of simulated time.
double energy_error(System s) {
  Stepper<NoCohesion> st;
  st.prime(s);
  const double e0 = totals(s).energy;
  double worst = 0;
  const uint64_t steps = static_cast<uint64_t>(std::llround(0.02 / s.dt));
  for (uint64_t k = 0; k < steps; k += 10) {
    st.run(s, 10);
    worst = std::max(worst, std::fabs(totals(s).energy - e0) / e0);
  }
  return worst;
}

// A cubic lattice of spheres pressed into each other (overlap 10 % of r) and set vibrating
// gently: every contact persists, so velocity Verlet's bounded O(dt^2) energy error shows
// cleanly.
System vibrating_lattice(double dt) {
  law::PairMaterial mat = law::make_material(1000, 2.0 / 7.0 * 1000, 1.0, 0.0, /*clamp=*/false);
  System s = testing::make_system(mat, dt, 2e-4);
  const double r = 0.001, a = 2 * r - 0.1 * r;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k)
        s.particles.add({a * i, a * j, a * k}, r, 2600, 0, 0.005 * Vec3{u(rng), u(rng), u(rng)});
  return s;
}

TEST(Conservation, EnergyErrorIsSecondOrderWithPersistentContacts) {
  const double e1 = energy_error(vibrating_lattice(4e-6));
  const double e2 = energy_error(vibrating_lattice(2e-6));
  EXPECT_LT(e1, 1e-2);
  EXPECT_NEAR(e1 / e2, 4.0, 0.5) << e1 << " " << e2;
}

TEST(Conservation, EnergyErrorBoundedAndShrinkingThroughCollisions) {
  // Contacts that start and end between steps add an error that depends on their phase in
  // the step; the total stays bounded and falls with dt.
  const double e1 = energy_error(cluster(1.0, 0.0, 4e-6, 2));
  const double e2 = energy_error(cluster(1.0, 0.0, 2e-6, 2));
  const double e3 = energy_error(cluster(1.0, 0.0, 1e-6, 2));
  EXPECT_LT(e1, 1e-2);
  EXPECT_LT(e2, e1);
  EXPECT_LT(e3, e2);
  EXPECT_GT(e1 / e3, 3.0) << e1 << " " << e3;
}

}  // namespace
}  // namespace pellet
