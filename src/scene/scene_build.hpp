// Turns a validated Scene into a System ready to run: the pan mesh (read or generated) with its
// AABB tree and motion, the contact tables, the time step, and the particles placed without
// overlap in the pan (largest first, random sequential addition, seeded).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/discrete_restitution.hpp"
#include "core/rolling_resistance.hpp"
#include "core/system.hpp"
#include "core/timestep.hpp"
#include "geometry/stl.hpp"
#include "scene/scene.hpp"

namespace pellet {

struct BuiltScene {
  System system;
  std::shared_ptr<const WallMesh> mesh;
  PanMotion spinning;       // the pan's motion once settling is over
  double settle_end = 0;    // s
  double end_time = 0;      // settle_end + duration (s)
  double bound_radius = 0;  // a particle farther than this from the pan origin has left (m)
  TimestepReport timestep;
  // contact.discrete_damping: what was derived per material (empty when off).
  std::vector<DiscreteDampingLine> discrete_damping;
  std::vector<double> type_radius, type_mass;
  std::vector<std::string> notes, warnings;  // printed at start
};

// Throws SceneError (bad values found only now, e.g. an unplaceable fill) or MeshError.
// With place_particles = false the system has no particles (a checkpoint supplies them).
BuiltScene build_scene(const Scene& scene, bool place_particles = true);

// Moves every particle by a random offset in [-size, size] (m) in each coordinate, drawn from
// `seed`: particles.perturbation and the accuracy report's chaos floor.
void perturb_positions(ParticleStore& p, double size, uint64_t seed);
// Mixed into particles.seed for particles.perturbation, so that it does not repeat the filling's
// random sequence.
constexpr uint64_t kPerturbSeed = 0x9e3779b97f4a7c15ULL;

// The neighbour-list skin of run.skin = 0 (m): max(r_min / 2, dt x 50 m/s), so a particle at
// 1 m/s uses a list for >= 25 steps. A performance choice only (the list is rebuilt before two
// particles' displacements sum to skin, NeighborList::needs_rebuild_given). Measured on the 55k
// paper bed (bench/README.md): best skin 0.5-0.8 mm at dt = 1e-5 (0.25 mm: 20-30 % slower), 0.25 mm
// at dt = 1e-6.
double auto_skin(double r_min, double dt);

// contact.damping as the law's enum (the scene is validated: "model" or "exact_clamped").
law::Damping contact_damping(const Scene& scene);
// run.dashpot_velocity as the law's enum (validated: "half_step" or "predicted").
law::DashpotVelocity dashpot_velocity(const Scene& scene);
// Whether the scene has rolling resistance (contact.rolling_friction or pan.rolling_friction >
// 0), and its law: EPSD with the scene's mu_r (pan.rolling_friction at the wall), eta_r, and the
// built scene's springs, radii and masses.
bool scene_has_rolling(const Scene& scene);
EpsdRolling scene_rolling(const Scene& scene, const BuiltScene& built);

// The pan's motion at time t: at rest until settle_end, then spinning with phase 0 there.
void set_pan_motion(BuiltScene& b, bool spinning);

}  // namespace pellet
