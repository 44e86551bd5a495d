// Stepper::run fuses each step's corrector with the next step's predictor into one pass; that
// must change nothing: run(s, n) and n calls of step(s) give the same state bit for bit, on a
// wet spinning pan (mesh walls, bridges, list rebuilds and reorderings inside the run).
#include <gtest/gtest.h>

#include <cstring>

#include "core/bridge_cohesion.hpp"
#include "core/stepper.hpp"
#include "scene/run.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"
#include "scene/scene_model.hpp"

namespace pellet {
namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Steps the scene with `st` fused (run) and a copy of it one step at a time, and compares them.
template <class St>
void run_fused_and_single(BuiltScene& b, St& st) {
  System& s = b.system;
  st.prime(s);
  // Settle a little in the resting pan, then spin: the charge moves against the wall.
  st.run(s, uint64_t(std::llround(b.settle_end / s.dt)));
  set_pan_motion(b, true);
  System single = s;  // the same state, stepped one step at a time
  const size_t builds0 = s.pairs.builds();
  const uint64_t steps = 1500;
  for (uint64_t k = 0; k < steps; k += 500) st.run(s, 500);  // chunks, as `pelletizer run`
  for (uint64_t k = 0; k < steps; ++k) st.step(single);
  ASSERT_GT(s.pairs.builds(), builds0 + 4) << "the lists must be rebuilt inside the run";
  const ParticleStore &p = s.particles, &q = single.particles;
  EXPECT_TRUE(same_bits(p.id, q.id));
  EXPECT_TRUE(same_bits(p.x, q.x));
  EXPECT_TRUE(same_bits(p.v, q.v));
  EXPECT_TRUE(same_bits(p.w, q.w));
  EXPECT_TRUE(same_bits(p.f, q.f));
  EXPECT_TRUE(same_bits(p.t, q.t));
  EXPECT_EQ(s.step, single.step);
  EXPECT_EQ(s.time, single.time);
  size_t bridges = 0;
  for (uint8_t st8 : s.pairs.state) bridges += (st8 & kBridgeAlive) != 0;
  EXPECT_GT(bridges, 50u) << "the charge must hold bridges for the test to cover them";
}

TEST(FusedSteps, RunIsBitIdenticalToSingleSteps) {
  const Scene sc = load_scene(
      "", {"--pan.diameter=0.16", "--pan.rim_height=0.06", "--pan.segments=48",
           "--particles.diameters=0.008,0.004,0.002", "--particles.counts=6,40,250",
           "--particles.settle_time=0.15", "--liquid.water_content=0.08", "--run.threads=2"});
  BuiltScene b = build_scene(sc, true);
  b.system.reorder_every = 2;
  with_scene_stepper(sc, b, [&](auto& st) { run_fused_and_single(b, st); });
}

}  // namespace
}  // namespace pellet
