// frame_stats with a parked particle (park_spilled: mass, inverse mass and inverse inertia 0):
// the energies stay finite (its rotational energy was 0 / 0), and it adds nothing. The settling
// check at the spin start against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "core/stepper.hpp"
#include "scene/diagnostics.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"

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
  ASSERT_TRUE(p.parked(1));
  Stepper<NoCohesion> stepper;
  stepper.prime(s);  // builds the neighbour list frame_stats visits
  const FrameStats st = frame_stats(s, nullptr, nullptr);
  EXPECT_TRUE(std::isfinite(st.rotational));
  EXPECT_DOUBLE_EQ(st.kinetic, 0.5 * p.mass[0] * 0.01);
  EXPECT_DOUBLE_EQ(st.potential, p.mass[0] * 9.81 * 0.1);
}

// rms speed over the particles in the pan (the parked one left out) against a tenth of the rim
// speed |omega| R: sqrt((0.3^2 + 0.4^2 + 0) / 3) = 0.2887 m/s > 0.1 x 4 rad/s x 0.14 m.
TEST(Diagnostics, SettleCheckComparesTheRmsSpeedWithTheRimSpeed) {
  System s;
  s.particles.add({0, 0, 0.01}, 0.001, 2600, 0, {0.3, 0, 0});
  s.particles.add({0.01, 0, 0.01}, 0.001, 2600, 0, {0, 0, -0.4});
  s.particles.add({0.02, 0, 0.01}, 0.002, 2600, 0);
  s.particles.add({0, 0, -100}, 0.002, 2600, 0, {10, 0, 0});
  ParticleStore& p = s.particles;
  p.mass[3] = p.inv_mass[3] = p.inv_inertia[3] = 0;  // parked
  GuardLimits g;
  g.pan_radius = 0.14;
  const SettleCheck moving = settle_check(s, g, -4.0);
  EXPECT_EQ(moving.particles, 3u);
  EXPECT_DOUBLE_EQ(moving.rms_speed, std::sqrt(0.25 / 3));
  EXPECT_DOUBLE_EQ(moving.rim_speed, 4.0 * 0.14);
  EXPECT_FALSE(moving.settled());
  const std::string w = settle_report(moving, 0.3);
  EXPECT_EQ(w.rfind("warning: the charge is still moving when the pan starts to spin at t = 0.3 s: "
                    "rms speed 0.29 m/s, more than 10 % of the rim speed 0.56 m/s",
                    0),
            0u)
      << w;
  EXPECT_NE(w.find("particles.settle_time"), std::string::npos);
  // Just below a tenth of the rim speed: settled.
  p.v[0] = {0.05, 0, 0};
  p.v[1] = {0, 0, -0.05};
  const SettleCheck resting = settle_check(s, g, 4.0);
  EXPECT_LT(resting.rms_speed, 0.1 * resting.rim_speed);
  EXPECT_TRUE(resting.settled());
  EXPECT_EQ(settle_report(resting, 0.6)
                .rfind("the pan starts to spin at t = 0.6 s; the charge has "
                       "settled",
                       0),
            0u);
}

// Over the rim or through the wall (park_spilled, check_guards), in the body frame of a
// generated 280 x 70 mm pan: a 1 mm sphere touching the inside of the wall near the rim top stays;
// one touching the outside of the wall 1.5 mm below the top (rolled over the edge, sliding down
// held by a wall bridge: centre within radius + r of the axis) is parked as spilled; one beside
// the wall 1 cm below the top is left to the guard, which calls it through the wall.
TEST(Diagnostics, OverTheRimIsSpilledThroughTheWallIsAGuard) {
  const Scene sc = load_scene("", {"--particles.diameters=0.001", "--particles.counts=3",
                                   "--pan.rpm=0", "--liquid.water_content=0"});
  BuiltScene b = build_scene(sc, false);
  System& s = b.system;
  const GuardLimits g = guard_limits(sc, b);
  const PanPose pose = pan_pose_at(s.walls.meshes[0].motion, 0);
  const double r = 0.0005, R = g.pan_radius, top = g.box_hi.z;
  ASSERT_NEAR(R, 0.14, 1e-9);
  s.particles.add(pose.to_world({R - 0.9 * r, 0, top - 2 * r}), r, 2600, 0);   // inside
  s.particles.add(pose.to_world({R + 0.9 * r, 0, top - 3 * r}), r, 2600, 0);   // outside, top
  s.particles.add(pose.to_world({R + 1.5 * r, 0, top - 20 * r}), r, 2600, 0);  // outside, low
  for (size_t i = 0; i < 3; ++i) s.particles.id[i] = int64_t(i);
  const std::vector<std::string> spilled = park_spilled(s, g);
  ASSERT_EQ(spilled.size(), 1u);
  EXPECT_NE(spilled[0].find("particle id 1 "), std::string::npos) << spilled[0];
  EXPECT_FALSE(s.particles.parked(0));
  EXPECT_TRUE(s.particles.parked(1));
  EXPECT_FALSE(s.particles.parked(2));
  const std::string why = check_guards(s, g);
  EXPECT_NE(why.find("particle id 2 "), std::string::npos) << why;
  EXPECT_NE(why.find("outside the pan wall"), std::string::npos) << why;
}

}  // namespace
}  // namespace pellet
