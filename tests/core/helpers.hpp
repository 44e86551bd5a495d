// Small scene builders shared by the tests (core, and io's checkpoint tests).
#pragma once
#include <random>
#include <vector>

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

// An open box of analytic planes, side L (m): the floor z = 0 and the walls x = 0, x = L,
// y = 0, y = L, facing in; wall material 0.
inline std::vector<PlaneWall> open_box_planes(double L) {
  return {{{0, 0, 0}, {0, 0, 1}, 0},
          {{0, 0, 0}, {1, 0, 0}, 0},
          {{L, 0, 0}, {-1, 0, 0}, 0},
          {{0, 0, 0}, {0, 1, 0}, 0},
          {{0, L, 0}, {0, -1, 0}, 0}};
}

// A polydisperse bed settling under gravity in a box of analytic planes: 600 spheres (2.5, 1 and
// 0.5 mm radii) on a jittered lattice, apart at the start, reordered every 2 list builds.
// typed: each radius its own particle type (all with the same material), so every particle
// of a type has its type's radius and mass; else all of type 0.
inline System settling_box(unsigned seed, bool typed = false) {
  law::PairMaterial mat = law::make_material(1000, 2.0 / 7.0 * 1000, 0.3, 0.5);
  System s = make_system(mat, 2e-5, 2e-4);
  if (typed) s.contacts = ContactTable(3, 1, mat);
  s.gravity = {0, 0, -9.81};
  s.walls.planes = open_box_planes(0.03);
  // A jittered lattice (pitch 5.2 mm, apart at the start), 25 per layer, falling onto the floor.
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-1e-4, 1e-4);
  const double radii[] = {0.0025, 0.001, 0.0005}, pitch = 0.0052;
  for (int k = 0; k < 600; ++k)
    s.particles.add(
        {0.003 + pitch * (k % 5) + jitter(rng), 0.003 + pitch * (k / 5 % 5) + jitter(rng),
         0.003 + pitch * (k / 25) + jitter(rng)},
        radii[k % 3], 2600, typed ? uint16_t(k % 3) : uint16_t(0));
  s.reorder_every = 2;
  return s;
}

}  // namespace pellet::testing
