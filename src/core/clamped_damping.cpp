#include "core/clamped_damping.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "liquid/root_find.hpp"

namespace pellet::law {

double clamped_time_factor(double z) {
  // a / sin(a) with a = acos(z), and u / sinh(u) with u = acosh(z): both -> 1 at z = 1 and are
  // well conditioned there (G = 1 - (z - 1) / 3 + O((z - 1)^2)).
  if (z < 1) {
    const double a = std::acos(z);
    return a > 0 ? a / std::sin(a) : 1.0;
  }
  const double u = std::acosh(z);
  return u > 0 ? u / std::sinh(u) : 1.0;
}

double clamped_restitution_of_ratio(double z) { return std::exp(-2 * z * clamped_time_factor(z)); }

double clamped_contact_time(double z) { return 2 * clamped_time_factor(z); }

double clamped_damping_ratio(double e) {
  if (!(e > 0 && e <= 1))
    throw std::invalid_argument("clamped_damping_ratio: restitution " + std::to_string(e) +
                                " is not in (0, 1]");
  if (e == 1) return 0;
  // 2 z G(z) rises monotonically from 0; solve it for -ln e (log form: exact down to tiny e).
  const double target = -std::log(e);
  auto f = [&](double z) { return 2 * z * clamped_time_factor(z) - target; };
  double hi = 1;
  while (f(hi) < 0) hi *= 2;  // 2 z G(z) ~ 2 ln(2 z): terminates for any e > 0
  const liquid::RootResult r = liquid::brent(f, 0.0, hi, f(0.0), f(hi), 0.0, 1e-15);
  return r.x;
}

double clamped_contact_duration(double k, double mstar, double eta) {
  const double z = eta / (2 * std::sqrt(k * mstar));
  return clamped_contact_time(z) * std::sqrt(mstar / k);
}

PairMaterial make_material(double kn, double kt, double restitution, double mu,
                           bool clamp_attractive, Damping damping) {
  PairMaterial m = make_material(kn, kt, restitution, mu, clamp_attractive);
  if (damping == Damping::exact_clamped) {
    if (!clamp_attractive)
      throw std::invalid_argument(
          "damping exact_clamped needs the clamped normal force (clamp_attractive)");
    m.cn = m.cn_law = clamped_damping_factor(restitution);
    m.cn_sqrt_kn = m.cn * std::sqrt(kn);
  }
  return m;
}

}  // namespace pellet::law
