#include "core/timestep.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/clamped_damping.hpp"

namespace pellet {

double stable_dt(double k, double mstar, double eta) {
  const double w0 = std::sqrt(k / mstar);
  const double z = eta / (2 * std::sqrt(k * mstar));
  return 2.0 / w0 * (std::sqrt(1 + 4 * z * z) - 2 * z);
}

double stable_dt_spring(double k, double mstar, double eta) {
  const double w0 = std::sqrt(k / mstar);
  const double z = eta / (2 * std::sqrt(k * mstar));
  return 2.0 / w0 * (std::sqrt(1 + z * z) - z);
}

double clamped_restitution(double restitution) {
  return law::clamped_restitution_of_ratio(0.5 * law::damping_factor(restitution));
}

double material_contact_duration(const law::PairMaterial& m, double mstar, law::Damping damping) {
  const double eta = m.cn * std::sqrt(mstar * m.kn);
  return damping == law::Damping::exact_clamped && m.clamp_attractive
             ? law::clamped_contact_duration(m.kn, mstar, eta)
             : law::contact_duration(m.kn, mstar, eta);
}

TimestepReport analyse_timestep(const ContactTable& table, const std::vector<double>& type_mass,
                                bool with_walls, law::Damping damping) {
  TimestepReport r;
  r.tc_min = r.dt_stable = r.dt_tangential = r.dt_packed = std::numeric_limits<double>::infinity();
  auto consider = [&](const law::PairMaterial& m, double mstar, const std::string& name) {
    const double eta_n = m.cn * std::sqrt(mstar * m.kn);
    const double tc = material_contact_duration(m, mstar, damping);
    // The tangential spring acts on the reduced tangential mass 2/7 m* (solid spheres).
    const double mt = 2.0 / 7.0 * mstar;
    const double eta_t = m.ct * std::sqrt(mstar * m.kt);
    const double st = stable_dt(m.kn, mstar, eta_n);
    const double stt = m.kt > 0 ? stable_dt_spring(m.kt, mt, eta_t) : INFINITY;
    const double stp = stable_dt(kPackedModeContacts * m.kn, mstar, kPackedModeContacts * eta_n);
    char line[240];
    std::snprintf(line, sizeof line,
                  "%-22s t_c = %.3e s, stable dt < %.3e s (packed bed < %.3e s, tangential "
                  "spring < %.3e s)",
                  name.c_str(), tc, st, stp, stt);
    r.lines.push_back(line);
    if (tc < r.tc_min) {
      r.tc_min = tc;
      r.tc_min_pair = name;
    }
    if (st < r.dt_stable) {
      r.dt_stable = st;
      r.stable_pair = name;
    }
    if (stp < r.dt_packed) {
      r.dt_packed = stp;
      r.packed_pair = name;
    }
    if (stt < r.dt_tangential) {
      r.dt_tangential = stt;
      r.tangential_pair = name;
    }
  };
  const int n = table.n_types();
  for (int a = 0; a < n; ++a)
    for (int b = a; b < n; ++b) {
      const double ma = type_mass[a], mb = type_mass[b];
      consider(table.pair(a, b), ma * mb / (ma + mb),
               "type " + std::to_string(a) + " - type " + std::to_string(b));
    }
  if (with_walls)
    for (int w = 0; w < table.n_wall_materials(); ++w)
      for (int a = 0; a < n; ++a)
        consider(table.wall(w, a), type_mass[a],
                 "type " + std::to_string(a) + " - wall " + std::to_string(w));
  return r;
}

}  // namespace pellet
