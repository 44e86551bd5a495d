// Rolling resistance composed into the force stage at compile time, as cohesion is (cohesion.hpp).
// NoRolling is empty: a scene without rolling friction instantiates no rolling code and holds no
// rolling history. A rolling law with `enabled = true` declares
//   static constexpr int history = 1;   its per-contact history: one Vec3, zero when the contact
//                                       ends; the neighbour list and the wall slots carry it over
//                                       rebuilds and the checkpoint saves it (as the tangential
//                                       spring)
//   const RollingPair& pair(ti, tj) const, wall(ti) const;   its parameters per type pair
// and the stepper calls law::rolling_torque for every touching contact, pairs and walls alike.
//   static constexpr double reach = 0;  how far beyond touching it acts (m): it acts only while
//                                       the surfaces touch
//
// EpsdRolling: the elastic-plastic spring-dashpot model (Ai, Chen, Rotter & Ooi, Powder Technol.
// 206 (2011) 269, "type C"; LIGGGHTS' rolling_friction epsd). The relative rolling rotation of
// the contact winds a spring torque M_k, increment -k_r (w_i - w_j)_t dt, whose magnitude is
// capped at the full mobilisation torque mu_r R_r F_n; while it is below the cap a dashpot
// M_d = -C_r (w_i - w_j)_t adds to it (at the cap, none: f = 0 in Ai et al.). The torque on i is
// M_k + M_d, on j its negative (no force: the pair's total angular momentum is kept).
//   k_r = 2.25 k_n mu_r^2 R_r^2 (N m/rad), R_r = R_i R_j / (R_i + R_j) (R_i at a wall);
//   C_r = eta_r 2 sqrt(I_r k_r), 1 / I_r = 1 / (I_i + m_i R_i^2) + 1 / (I_j + m_j R_j^2)
//   (solid spheres: I + m R^2 = 1.4 m R^2; a wall's term is 0).
// (w_i - w_j)_t is the part in the contact's tangent plane: twisting about n is not resisted.
// A sphere rolling on a plane under it decelerates at (5/7) mu_r g once M_k is at its cap; on a
// slope it stops if tan(slope) < mu_r.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/contact_table.hpp"

namespace pellet {

struct NoRolling {
  static constexpr bool enabled = false;
  static constexpr int history = 0;
  static constexpr double reach = 0;
};

// One contact's rolling parameters.
struct RollingPair {
  double kr = 0;          // rolling stiffness k_r (N m/rad)
  double cap_per_fn = 0;  // mu_r R_r (m): the spring torque's cap per newton of normal force
  double cr = 0;          // dashpot C_r (N m s/rad)
};

class EpsdRolling {
 public:
  static constexpr bool enabled = true;
  static constexpr int history = 1;   // the spring torque M_k (N m), world frame
  static constexpr double reach = 0;  // m beyond touching

  EpsdRolling() = default;
  // Per particle type its radius (m) and mass (kg); the springs k_n of `contacts` (pairs, and
  // wall material 0); mu_r for pairs and for the wall, and eta_r, the dashpot's fraction of
  // critical. Throws std::invalid_argument for negative or non-finite values.
  EpsdRolling(const ContactTable& contacts, const std::vector<double>& type_radius,
              const std::vector<double>& type_mass, double mu_r, double mu_r_wall, double eta_r);

  const RollingPair& pair(uint16_t ti, uint16_t tj) const { return pp_[size_t(ti) * n_ + tj]; }
  const RollingPair& wall(uint16_t ti) const { return pw_[ti]; }

  // The explicit rolling spring-dashpot's stability limit (s) over every pair and wall contact:
  // 2 (sqrt(1 + eta_r^2) - eta_r) / sqrt(k_r / I_r), for a contact alone. *which names the
  // contact (e.g. "type 1 - wall").
  double stable_dt(std::string* which = nullptr) const;

 private:
  size_t n_ = 0;
  double eta_r_ = 0;
  std::vector<RollingPair> pp_, pw_;
  std::vector<double> pair_inertia_, wall_inertia_;  // I_r (kg m^2)
};

namespace law {

// The rolling torque on body i of one touching contact (N m); body j takes its negative.
//  n: unit normal; w_rel: w_i - w_j (rad/s), the half-step spins (the rotation that happened
//  over the step, as the tangential spring takes the half-step velocity); fn: the normal force
//  (N); spring: M_k, updated in place: turned into the current tangent plane (length kept, as
//  the tangential spring), wound by -k_r dt w_rel_t, capped at mu_r R_r max(fn, 0).
template <class V>
[[gnu::always_inline]] inline V rolling_torque(const RollingPair& r, const V& n, const V& w_rel,
                                               double fn, double dt, V& spring) {
  const double len2 = norm2(spring);
  if (len2 > 0) {
    const V p = spring - dot(spring, n) * n;
    const double p2 = norm2(p);
    spring = p2 > 0 ? p * std::sqrt(len2 / p2) : V{};
  }
  const V wt = w_rel - dot(w_rel, n) * n;
  spring -= (r.kr * dt) * wt;
  const double cap = r.cap_per_fn * std::max(fn, 0.0);
  const double s2 = norm2(spring);
  if (s2 > cap * cap) {  // full mobilisation: plastic rolling, no dashpot
    spring = s2 > 0 ? spring * (cap / std::sqrt(s2)) : V{};
    return spring;
  }
  return spring - r.cr * wt;
}

}  // namespace law
}  // namespace pellet
