// The scene option contact.damping (model | exact_clamped): parsed and validated, and turned by
// build_scene into the materials' damping and the time-step analysis that fit it.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/clamped_damping.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"

namespace pellet {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string error_of(const std::vector<std::string>& overrides) {
  try {
    load_scene("", overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(ContactDamping, OptionParsedValidatedAndRoundTrips) {
  EXPECT_EQ(load_scene("", {}).contact.damping, "model");
  const Scene s = load_scene("", {"--contact.damping=exact_clamped"});
  EXPECT_EQ(s.contact.damping, "exact_clamped");
  EXPECT_EQ(contact_damping(s), law::Damping::exact_clamped);
  EXPECT_NE(s.effective_text.find("damping = exact_clamped"), std::string::npos);
  EXPECT_NE(error_of({"--contact.damping=exact"}).find("contact.damping"), std::string::npos);
  const std::string unclamped =
      error_of({"--contact.damping=exact_clamped", "--contact.clamp_attractive=false"});
  EXPECT_NE(unclamped.find("clamp_attractive"), std::string::npos) << unclamped;
}

// exact_clamped: every pair and wall material has the clamped law's exact factor (the wall's own
// restitution included), and t_c is the clamped contact's duration of the smallest pair.
TEST(ContactDamping, BuildUsesExactFactorAndClampedDuration) {
  const std::vector<std::string> common{"--particles.diameters=0.004,0.002",
                                        "--particles.counts=1,1", "--pan.restitution=0.5"};
  std::vector<std::string> exact = common;
  exact.push_back("--contact.damping=exact_clamped");
  const BuiltScene bm = build_scene(load_scene("", common), false);
  const BuiltScene be = build_scene(load_scene("", exact), false);
  EXPECT_DOUBLE_EQ(bm.system.contacts.pair(1, 1).cn_law, law::damping_factor(0.1));
  EXPECT_DOUBLE_EQ(be.system.contacts.pair(1, 1).cn_law, law::clamped_damping_factor(0.1));
  EXPECT_DOUBLE_EQ(be.system.contacts.pair(0, 1).cn_law, law::clamped_damping_factor(0.1));
  EXPECT_DOUBLE_EQ(be.system.contacts.wall(0, 1).cn_law, law::clamped_damping_factor(0.5));
  EXPECT_DOUBLE_EQ(be.system.contacts.pair(1, 1).ct, law::damping_factor(0.1));  // model's
  // Smallest pair: two 2 mm spheres, m* = m / 2.
  const double m = 2600 * 4.0 / 3.0 * kPi * std::pow(0.001, 3), mstar = m / 2;
  const double w0 = std::sqrt(1000 / mstar);
  EXPECT_NEAR(be.timestep.tc_min, law::clamped_contact_time(law::clamped_damping_ratio(0.1)) / w0,
              1e-12 * be.timestep.tc_min);
  EXPECT_NEAR(
      bm.timestep.tc_min,
      law::contact_duration(1000, mstar, law::damping_factor(0.1) * std::sqrt(mstar * 1000)),
      1e-12 * bm.timestep.tc_min);
  EXPECT_NEAR(be.timestep.tc_min / bm.timestep.tc_min, 1.8522 / 3.8951, 1e-3);
  // dt = auto follows t_c. With the dashpots uncapped the larger damping lowers the stability
  // limit; capped (the default) the limit is the spring's alone, 2 sqrt(0.9 m* / k), for both.
  EXPECT_NEAR(be.system.dt, be.timestep.tc_min / RunSpec{}.steps_per_contact, 1e-18);
  EXPECT_LT(be.system.dt, be.timestep.dt_stable);
  EXPECT_DOUBLE_EQ(be.timestep.dt_stable, bm.timestep.dt_stable);
  EXPECT_NEAR(be.timestep.dt_stable, 2 * std::sqrt(0.9 * mstar / 1000), 1e-15);
  std::vector<std::string> uncapped_model = common, uncapped_exact = exact;
  uncapped_model.push_back("--run.dashpot_cap=false");
  uncapped_exact.push_back("--run.dashpot_cap=false");
  const BuiltScene um = build_scene(load_scene("", uncapped_model), false);
  const BuiltScene ue = build_scene(load_scene("", uncapped_exact), false);
  EXPECT_LT(ue.timestep.dt_stable, um.timestep.dt_stable);
  EXPECT_LT(um.timestep.dt_stable, bm.timestep.dt_stable);
}

}  // namespace
}  // namespace pellet
