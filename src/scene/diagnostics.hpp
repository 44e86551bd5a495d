// Per-frame statistics (energies, contact counts) and the run's guards: cheap checks every
// chunk of steps (O(N), plus one pass over the pair list) that stop a run which went unstable
// and say which particle, which quantity, and what to change.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/system.hpp"
#include "geometry/pan_motion.hpp"
#include "scene/scene.hpp"

namespace pellet {

struct BuiltScene;

// Fewer steps per shortest contact than this gives a warning (restitution error of several %).
inline constexpr double kMinStepsPerContact = 10;

struct FrameStats {
  double kinetic = 0, rotational = 0, potential = 0, elastic = 0;  // J; potential m g z
  int64_t contacts = 0, bridges = 0, wall_contacts = 0;
};

// Bits of the per-particle `wall` array of a frame: touching the pan, held by a wall bridge.
constexpr int32_t kWallTouching = 1, kWallBridge = 2;

// Energies and counts; fills per-particle coordination numbers, bridge counts and wall bits
// (kWallTouching | kWallBridge) when asked.
FrameStats frame_stats(System& s, std::vector<int32_t>* coordination, std::vector<int32_t>* bridges,
                       std::vector<int32_t>* wall = nullptr);

struct GuardLimits {
  double max_overlap_ratio = 4;  // overlap / smaller radius
  double max_speed = 0;          // m/s: beyond it the kinetic energy has no physical source
  double bound_radius = 0;       // m from the pan origin: beyond it a particle has left the pan
  Vec3 origin;
  // The pan's body-frame box: a particle outside it has left the pan, over the open rim (above
  // the box) or through the wall (beside or below it).
  bool has_pan = false;
  Vec3 box_lo, box_hi;
  double pan_radius = 0;  // largest distance of a mesh vertex from the body axis (m)
};

GuardLimits guard_limits(const Scene& sc, const BuiltScene& b);

// Particles that went over the pan's open rim are reported and parked (taken out of the run:
// massless, at rest, far below the pan): a pan that spills is physics, not a failure.
std::vector<std::string> park_spilled(System& s, const GuardLimits& g);
// Parks particle i (ParticleStore::park) 100 m (plus 5 cm per id) below `origin` (the pan's).
void park(ParticleStore& p, size_t i, const Vec3& origin);

// Empty when all is well; otherwise the diagnostic.
std::string check_guards(const System& s, const GuardLimits& g);

// The charge when the pan starts to spin: the rms speed of the particles in the pan (m/s)
// against the rim speed |omega| R it is about to be spun at. Above a tenth of the rim speed the
// charge is still falling or sliding from the fill: the settling did not finish, and the start
// of the spinning run carries that motion. A settled charge in the resting pan is at rest: the
// quick scene's bed at about 1e-6 m/s median; its rms speed of 3-8 mm/s, against a rim speed of
// 0.57 m/s, is carried by a dozen fine doublets rolling in the pan's corner (the paper's model
// has no rolling resistance; contact.rolling_friction > 0 brings them to rest).
struct SettleCheck {
  double rms_speed = 0, rim_speed = 0;  // m/s
  size_t particles = 0;                 // in the pan
  static constexpr double kMaxRimFraction = 0.1;
  bool settled() const { return !(rms_speed > kMaxRimFraction * rim_speed); }
};
SettleCheck settle_check(const System& s, const GuardLimits& g, double omega);
// One line for the run's output at the spin start t (s): the rms speed, and when the charge has
// not settled, a warning that says so and what to change.
std::string settle_report(const SettleCheck& c, double t);

}  // namespace pellet
