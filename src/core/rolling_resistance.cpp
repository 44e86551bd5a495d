#include "core/rolling_resistance.hpp"

#include <stdexcept>
#include <string>

namespace pellet {
namespace {
// I + m R^2 of a solid sphere (kg m^2): (2/5 + 1) m R^2.
double rolling_inertia(double r, double m) { return 1.4 * m * r * r; }
}  // namespace

EpsdRolling::EpsdRolling(const ContactTable& contacts, const std::vector<double>& type_radius,
                         const std::vector<double>& type_mass, double mu_r, double mu_r_wall,
                         double eta_r)
    : n_(type_radius.size()), eta_r_(eta_r) {
  auto check = [](double v, const char* what) {
    if (!(std::isfinite(v) && v >= 0))
      throw std::invalid_argument(std::string("EpsdRolling: ") + what + " must be finite and >= 0");
  };
  check(mu_r, "mu_r");
  check(mu_r_wall, "mu_r at the wall");
  check(eta_r, "eta_r");
  if (type_mass.size() != n_ || int(n_) != contacts.n_types())
    throw std::invalid_argument("EpsdRolling: one radius and one mass per contact-table type");
  pp_.resize(n_ * n_);
  pair_inertia_.resize(n_ * n_);
  pw_.resize(n_);
  wall_inertia_.resize(n_);
  auto make = [&](double kn, double mu, double rr, double ir) {
    RollingPair p;
    p.kr = 2.25 * kn * mu * mu * rr * rr;
    p.cap_per_fn = mu * rr;
    p.cr = eta_r * 2 * std::sqrt(ir * p.kr);
    return p;
  };
  for (size_t a = 0; a < n_; ++a) {
    const double ra = type_radius[a], ia = rolling_inertia(ra, type_mass[a]);
    for (size_t b = 0; b < n_; ++b) {
      const double rb = type_radius[b], ib = rolling_inertia(rb, type_mass[b]);
      const double ir = 1.0 / (1.0 / ia + 1.0 / ib);
      pair_inertia_[a * n_ + b] = ir;
      pp_[a * n_ + b] = make(contacts.pair(int(a), int(b)).kn, mu_r, ra * rb / (ra + rb), ir);
    }
    wall_inertia_[a] = ia;
    pw_[a] =
        make(contacts.n_wall_materials() > 0 ? contacts.wall(0, int(a)).kn : 0, mu_r_wall, ra, ia);
  }
}

double EpsdRolling::stable_dt(std::string* which) const {
  double best = INFINITY;
  const double factor = 2 * (std::sqrt(1 + eta_r_ * eta_r_) - eta_r_);
  auto consider = [&](const RollingPair& p, double ir, const std::string& name) {
    if (!(p.kr > 0 && ir > 0)) return;
    const double dt = factor / std::sqrt(p.kr / ir);
    if (dt < best) {
      best = dt;
      if (which) *which = name;
    }
  };
  for (size_t a = 0; a < n_; ++a) {
    for (size_t b = a; b < n_; ++b)
      consider(pp_[a * n_ + b], pair_inertia_[a * n_ + b],
               "type " + std::to_string(a) + " - type " + std::to_string(b));
    consider(pw_[a], wall_inertia_[a], "type " + std::to_string(a) + " - wall");
  }
  return best;
}

}  // namespace pellet
