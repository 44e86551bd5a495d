// Small scene builders shared by the core tests.
#pragma once
#include "core/stepper.hpp"
#include "core/system.hpp"
#include "core/timestep.hpp"

namespace pellet::testing {

// A system with one particle type of the given material and no walls, no gravity.
inline System make_system(const law::PairMaterial& mat, double dt, double skin) {
  System s;
  s.contacts = ContactTable(1, 1, mat);
  s.gravity = {0, 0, 0};
  s.dt = dt;
  s.pairs.configure(skin, 0.0);
  return s;
}

// Reduced mass of particles i, j.
inline double reduced_mass(const System& s, size_t i, size_t j) {
  return s.particles.mass[i] * s.particles.mass[j] / (s.particles.mass[i] + s.particles.mass[j]);
}

// Derives s's normal damping for the discrete scheme at s.dt, as scenes do
// (contact.discrete_damping; type_mass: kg per type, a wall's m* is the particle's mass).
inline void derive_damping(System& s, const std::vector<double>& type_mass, bool with_walls) {
  derive_discrete_damping(s.contacts, type_mass, with_walls, s.dt, s.dashpot);
}

}  // namespace pellet::testing
