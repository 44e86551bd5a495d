#include "core/timestep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/clamped_damping.hpp"

namespace pellet {

double stable_dt(double k, double mstar, double eta, law::DashpotVelocity velocity) {
  const double w0 = std::sqrt(k / mstar);
  // z_eff: z, or 2 z for the predicted velocity; h^2 + 4 h z_eff = 4 at h = 2 (sqrt(1 + z_eff^2)
  // - z_eff).
  const double z =
      eta / (2 * std::sqrt(k * mstar)) * (velocity == law::DashpotVelocity::predicted ? 2.0 : 1.0);
  return 2.0 / w0 * (std::sqrt(1 + z * z) - z);
}

double stable_dt_capped(double k, double m_split) {
  return 2.0 * std::sqrt(law::kDashpotCapFill * m_split / k);
}

double stable_dt_spring(double k, double mstar, double eta) {
  return stable_dt(k, mstar, eta, law::DashpotVelocity::half_step);
}

double clamped_restitution(double restitution) {
  return law::clamped_restitution_of_ratio(0.5 * law::damping_factor(restitution));
}

double material_contact_duration(const law::PairMaterial& m, double mstar, law::Damping damping) {
  const double eta = m.cn_law * std::sqrt(mstar * m.kn);
  return damping == law::Damping::exact_clamped && m.clamp_attractive
             ? law::clamped_contact_duration(m.kn, mstar, eta)
             : law::contact_duration(m.kn, mstar, eta);
}

TimestepReport analyse_timestep(const ContactTable& table, const std::vector<double>& type_mass,
                                bool with_walls, law::Damping damping,
                                law::DashpotVelocity velocity, bool cap) {
  TimestepReport r;
  r.tc_min = r.dt_stable = r.dt_tangential = r.dt_packed = r.dt_packed_spin =
      std::numeric_limits<double>::infinity();
  auto consider = [&](const law::PairMaterial& m, double mstar, const std::string& name) {
    const double eta_n = m.cn * std::sqrt(mstar * m.kn);
    const double tc = material_contact_duration(m, mstar, damping);
    // The tangential spring acts on the reduced tangential mass 2/7 m* (solid spheres).
    const double mt = 2.0 / 7.0 * mstar;
    const double eta_t = m.ct * std::sqrt(mstar * m.kt);
    double st = stable_dt(m.kn, mstar, eta_n, velocity);
    double stt = m.kt > 0 ? stable_dt_spring(m.kt, mt, eta_t) : INFINITY;
    const double n_spin = 2.5 * kPackedModeContacts;
    double sts = m.kt > 0 ? stable_dt_spring(n_spin * m.kt, mstar, n_spin * eta_t) : INFINITY;
    double stp =
        stable_dt(kPackedModeContacts * m.kn, mstar, kPackedModeContacts * eta_n, velocity);
    if (cap) {  // the cap's bound where it is the larger: one contact, and n of them each
      const double n = kPackedModeContacts;
      st = std::max(st, stable_dt_capped(m.kn, mstar));
      stp = std::max(stp, stable_dt_capped(m.kn, mstar / n));
      if (m.kt > 0) {
        stt = std::max(stt, stable_dt_capped(m.kt, mt));
        sts = std::max(sts, stable_dt_capped(m.kt, mt / n));
      }
    }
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
    if (sts < r.dt_packed_spin) {
      r.dt_packed_spin = sts;
      r.packed_spin_pair = name;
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

TimestepChoice choose_timestep(ContactTable& table, const std::vector<double>& type_mass,
                               bool with_walls, double dt_given, double steps_per_contact,
                               law::Damping damping, law::DashpotVelocity velocity, bool discrete,
                               bool cap) {
  const ContactTable law_table = table;
  TimestepChoice c;
  auto analyse_at = [&](double dt) {
    table = law_table;
    c.damping.clear();
    if (discrete)
      c.damping = derive_discrete_damping(table, type_mass, with_walls, dt, velocity, cap);
    c.report = analyse_timestep(table, type_mass, with_walls, damping, velocity, cap);
  };
  const double tc =
      analyse_timestep(law_table, type_mass, with_walls, damping, velocity, cap).tc_min;
  c.dt = dt_given > 0 ? dt_given : tc / steps_per_contact;
  analyse_at(c.dt);
  auto limit = [&] { return std::min(c.report.dt_packed, c.report.dt_packed_spin); };
  if (dt_given > 0 || c.dt <= limit()) return c;
  c.limited = true;
  for (int it = 0; it < 100 && c.dt > kPackedMargin * limit(); ++it) {
    c.dt = std::min(kPackedMargin * limit(), c.dt * (1 - 1e-9));
    analyse_at(c.dt);
  }
  return c;
}

}  // namespace pellet
