// Cohesion laws composed into the force stage at compile time (style.md: MercuryDPM-like
// Species<Normal, Friction, Adhesive>). NoCohesion is empty: a dry scene instantiates no
// bridge code at all. A cohesion law with `enabled = true` provides
//   double pair_rupture_gap(uint16_t type_i, uint16_t type_j) const;   (m)
//   double pair_force(uint16_t type_i, uint16_t type_j, double gap) const; (N, >= 0)
//   double wall_rupture_gap(uint16_t type_i) const;
//   double wall_force(uint16_t type_i, double gap) const;
// where gap is the surface gap (m; <= 0 while touching) and the force pulls the bodies together.
// Particle types are size classes (one radius and liquid volume each), so the types are all a
// bridge needs; the force stage has them in its packed copy of the partner (PartnerData).
// Whether a bridge exists is the contact's history (the kBridgeAlive state bit), by bridge_alive.
#pragma once

namespace pellet {

// The bridge's hysteresis rule (model.md section 3), for pairs and walls alike: a bridge forms
// when the surfaces touch (gap <= 0), survives while gap <= rupture_gap (m), and once broken
// stays broken until the next touch.
[[gnu::always_inline]] inline bool bridge_alive(bool was_alive, double gap, double rupture_gap) {
  return gap <= 0 || (was_alive && gap <= rupture_gap);
}

struct NoCohesion {
  static constexpr bool enabled = false;
};

}  // namespace pellet
