// Small scene builders shared by the core tests.
#pragma once
#include "core/stepper.hpp"
#include "core/system.hpp"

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

}  // namespace pellet::testing
