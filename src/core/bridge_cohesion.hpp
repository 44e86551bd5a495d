// Liquid-bridge cohesion for the force stage (model.md section 3), composed in at compile time
// (see cohesion.hpp). Particle types are size classes: every particle of a type has the same
// radius and liquid volume, so each (type, type) and (type, wall) pair has one bridge volume
// and effective radius, prepared once (rupture gap and table stencil) at start-up. The per-
// contact cost is then one 4-point stencil along the gap (BridgeTable::force(Row, gap)).
// BridgeCohesionDirect solves the closure per contact instead (slow; the accuracy reference).
#pragma once
#include <memory>
#include <vector>

#include "core/particles.hpp"
#include "liquid/bridge.hpp"
#include "liquid/bridge_table.hpp"

namespace pellet {

struct BridgeSetup {
  liquid::BridgeParams particle_params, wall_params;  // gamma, theta, closure, rupture
  double bridge_fraction = liquid::kBridgeFraction;
  std::vector<double> type_radius, type_liquid;  // per type: radius (m), liquid volume (m^3)
};

class BridgeCohesion {
 public:
  static constexpr bool enabled = true;
  BridgeCohesion() = default;
  // Builds the tables over the V* range the scene's pairs use.
  explicit BridgeCohesion(const BridgeSetup& setup);

  double pair_rupture_gap(uint16_t ti, uint16_t tj) const { return pp_[ti * n_ + tj].rupture_gap; }
  // Touching (gap <= 0) the table's value at gap 0, kept per type pair: a touching pair, most
  // of the pairs with a bridge, then needs no stencil.
  double pair_force(uint16_t ti, uint16_t tj, double gap) const {
    const size_t k = ti * n_ + tj;
    return gap <= 0 ? pp_contact_[k] : pair_table_->force(pp_[k], gap);
  }
  double wall_rupture_gap(uint16_t ti) const { return pw_[ti].rupture_gap; }
  double wall_force(uint16_t ti, double gap) const {
    return gap <= 0 ? pw_contact_[ti] : wall_table_->force(pw_[ti], gap);
  }
  // Largest rupture gaps (m): how far the neighbour search and wall queries must reach.
  double pair_reach() const { return pair_reach_; }
  double wall_reach() const { return wall_reach_; }
  // Rupture gap per (type, type) pair (n x n, row major) and per type at the wall (m).
  std::vector<double> pair_reach_table() const {
    std::vector<double> r(pp_.size());
    for (size_t k = 0; k < pp_.size(); ++k) r[k] = pp_[k].rupture_gap;
    return r;
  }
  std::vector<double> wall_reach_table() const {
    std::vector<double> r(pw_.size());
    for (size_t k = 0; k < pw_.size(); ++k) r[k] = pw_[k].rupture_gap;
    return r;
  }
  int n_types() const { return n_; }
  double table_error() const;  // measured max relative interpolation error of the tables
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  int n_ = 0;
  std::shared_ptr<const liquid::BridgeTable> pair_table_, wall_table_;
  std::vector<liquid::BridgeTable::Row> pp_, pw_;
  std::vector<double> pp_contact_, pw_contact_;  // force at gap 0 (N)
  double pair_reach_ = 0, wall_reach_ = 0;
  std::vector<std::string> warnings_;
};

// Same law through the direct closure solve (Brent root find per contact and step).
class BridgeCohesionDirect {
 public:
  static constexpr bool enabled = true;
  BridgeCohesionDirect() = default;
  explicit BridgeCohesionDirect(const BridgeSetup& setup);
  double pair_rupture_gap(uint16_t ti, uint16_t tj) const { return pair_sc_[ti * n_ + tj]; }
  double pair_force(uint16_t ti, uint16_t tj, double gap) const {
    const size_t k = ti * n_ + tj;
    return liquid::bridge_force_direct(pair_reff_[k], pair_v_[k], gap, s_.particle_params);
  }
  double wall_rupture_gap(uint16_t ti) const { return wall_sc_[ti]; }
  double wall_force(uint16_t ti, double gap) const {
    return liquid::bridge_force_direct(wall_reff_[ti], wall_v_[ti], gap, s_.wall_params);
  }
  double pair_reach() const;
  double wall_reach() const;

 private:
  BridgeSetup s_;
  size_t n_ = 0;
  std::vector<double> pair_reff_, pair_v_, pair_sc_, wall_reff_, wall_v_, wall_sc_;
};

}  // namespace pellet
