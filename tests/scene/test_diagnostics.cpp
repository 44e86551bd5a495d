// frame_stats with a parked particle (park_spilled: mass, inverse mass and inverse inertia 0):
// the energies stay finite (its rotational energy was 0 / 0), and it adds nothing.
#include <gtest/gtest.h>

#include <cmath>

#include "core/stepper.hpp"
#include "scene/diagnostics.hpp"

namespace pellet {
namespace {

TEST(Diagnostics, ParkedParticleLeavesEnergiesFinite) {
  System s;
  s.contacts = ContactTable(1, 1, law::make_material(1000, 300, 0.5, 0.5));
  s.gravity = {0, 0, -9.81};
  s.pairs.configure(1e-4, 0.0);
  s.particles.add({0, 0, 0.1}, 0.001, 2600, 0, {0.1, 0, 0});
  s.particles.add({0, 0, -100}, 0.002, 2600, 0);
  ParticleStore& p = s.particles;
  p.mass[1] = p.inv_mass[1] = p.inv_inertia[1] = 0;  // as park_spilled leaves it
  ASSERT_TRUE(is_parked(p, 1));
  Stepper<NoCohesion> stepper;
  stepper.prime(s);  // builds the neighbour list frame_stats visits
  const FrameStats st = frame_stats(s, nullptr, nullptr);
  EXPECT_TRUE(std::isfinite(st.rotational));
  EXPECT_DOUBLE_EQ(st.kinetic, 0.5 * p.mass[0] * 0.01);
  EXPECT_DOUBLE_EQ(st.potential, p.mass[0] * 9.81 * 0.1);
}

}  // namespace
}  // namespace pellet
