// Cohesion laws composed into the force stage at compile time (style.md: MercuryDPM-like
// Species<Normal, Friction, Adhesive>). NoCohesion is empty: a dry scene instantiates no
// bridge code at all. A cohesion law with `enabled = true` provides
//   double pair_rupture_gap(const ParticleStore&, uint32_t i, uint32_t j) const;   (m)
//   double pair_force(const ParticleStore&, uint32_t i, uint32_t j, double gap) const; (N, >= 0)
//   double wall_rupture_gap(const ParticleStore&, uint32_t i) const;
//   double wall_force(const ParticleStore&, uint32_t i, double gap) const;
// where gap is the surface gap (m; <= 0 while touching) and the force pulls the bodies together.
#pragma once

namespace pellet {

struct NoCohesion {
  static constexpr bool enabled = false;
};

}  // namespace pellet
