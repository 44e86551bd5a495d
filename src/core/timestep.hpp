// Time-step analysis (model.md section 5): contact durations of every pair of particle types
// and of particle-wall contacts, the integrator's stability limit, and dt = auto.
#pragma once
#include <string>
#include <vector>

#include "core/contact_table.hpp"

namespace pellet {

struct TimestepReport {
  double tc_min = 0;        // smallest contact duration (s)
  std::string tc_min_pair;  // which pair ("type 4 - type 4", "type 4 - wall 0")
  double dt_stable = 0;     // largest stable dt of the integrator (s)
  std::string stable_pair;
  std::vector<std::string> lines;  // one per pair: t_c and the stability limit
};

// Stability limit of velocity Verlet (central difference) for a damped linear contact:
// dt < (2 / w0) (sqrt(1 + z^2) - z), w0 = sqrt(k / m*), z = eta / (2 sqrt(k m*))
// (Belytschko & Hughes 1983, central difference with viscous damping).
double stable_dt(double k, double mstar, double eta);

// Restitution the clamped law (normal force max(k delta - eta v_n, 0)) actually gives when eta
// is derived from `restitution` with law::damping_factor (exact for the unclamped law only):
// the dimensionless impact x'' = -max(x + 2 z x', 0) integrated with RK4 (z = damping ratio).
// E.g. 0.1 -> 0.25, 0.5 -> 0.55, 0.9 -> 0.90.
double clamped_restitution(double restitution);

// type_mass: mass of each particle type (kg; the smallest of the type when they differ).
TimestepReport analyse_timestep(const ContactTable& table, const std::vector<double>& type_mass,
                                bool with_walls);

}  // namespace pellet
