#include "core/bridge_cohesion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace pellet {

BridgeCohesion::BridgeCohesion(const BridgeSetup& setup)
    : n_(static_cast<int>(setup.type_radius.size())) {
  const size_t n = setup.type_radius.size();
  // V* range of every pair the scene can form, with a margin for interpolation stencils.
  double pmin = INFINITY, pmax = 0, wmin = INFINITY, wmax = 0;
  std::vector<double> pr(n * n), pv(n * n), wr(n), wv(n);
  for (size_t a = 0; a < n; ++a) {
    for (size_t b = 0; b < n; ++b) {
      pr[a * n + b] = liquid::r_eff_pair(setup.type_radius[a], setup.type_radius[b]);
      pv[a * n + b] = liquid::bridge_volume_pair(setup.type_liquid[a], setup.type_liquid[b],
                                                 setup.bridge_fraction);
      const double vs = pv[a * n + b] / std::pow(pr[a * n + b], 3);
      if (vs > 0) {  // a pair without liquid has no bridge and stays out of the table's range
        pmin = std::min(pmin, vs);
        pmax = std::max(pmax, vs);
      }
    }
    wr[a] = liquid::r_eff_wall(setup.type_radius[a]);
    wv[a] = liquid::bridge_volume_wall(setup.type_liquid[a], setup.bridge_fraction);
    const double vs = wv[a] / std::pow(wr[a], 3);
    if (vs > 0) {
      wmin = std::min(wmin, vs);
      wmax = std::max(wmax, vs);
    }
  }
  // No liquid at all (w = 0): any valid table range; every bridge is then the empty one below.
  if (!(pmax > 0)) pmin = pmax = 1e-3;
  if (!(wmax > 0)) wmin = wmax = 1e-3;
  // Zero liquid volume: no bridge (rupture gap 0, force 0), on a valid stencil of the table.
  auto prepare = [](const liquid::BridgeTable& t, double r_eff, double volume) {
    if (volume > 0) return t.prepare(r_eff, volume);
    liquid::BridgeTable::Prepared b = t.prepare(r_eff, t.vstar_min() * r_eff * r_eff * r_eff);
    b.rupture_gap = b.t_scale = b.force_scale = 0;
    return b;
  };
  auto range = [](double lo, double hi) {
    return std::pair{lo / 1.5, std::max(hi * 1.5, lo * 2.25)};
  };
  const auto [plo, phi] = range(pmin, pmax);
  pair_table_ = std::make_shared<liquid::BridgeTable>(setup.particle_params, plo, phi);
  const auto [wlo, whi] = range(wmin, wmax);
  wall_table_ = std::make_shared<liquid::BridgeTable>(setup.wall_params, wlo, whi);
  pp_.resize(n * n);
  pw_.resize(n);
  // Pairings (type pairs a <= b, and each type against the wall) outside the closures' validity,
  // gathered into one warning that names them by diameter, with what saturates as footnotes.
  std::vector<std::string> outside, footnotes;
  auto name = [&](size_t a) {
    char t[32];
    std::snprintf(t, sizeof t, "%g mm", 2000 * setup.type_radius[a]);
    return std::string(t);
  };
  auto check = [&](const std::string& who, double vstar, const liquid::BridgeParams& params) {
    const std::vector<std::string> notes = liquid::saturation_notes(vstar, params);
    if (!(vstar > liquid::kVstarValidityLimit) && notes.empty()) return;
    char t[64];
    std::snprintf(t, sizeof t, " %.3g", vstar);
    std::string entry = who + t;
    std::vector<size_t> marks;  // footnote indices, ascending
    for (const std::string& note : notes) {
      const auto at = std::find(footnotes.begin(), footnotes.end(), note);
      marks.push_back(size_t(at - footnotes.begin()));
      if (at == footnotes.end()) footnotes.push_back(note);
    }
    std::sort(marks.begin(), marks.end());
    for (size_t k = 0; k < marks.size(); ++k)
      entry += (k ? ", " : " [") + std::string(1, char('a' + marks[k])) +
               (k + 1 == marks.size() ? "]" : "");
    outside.push_back(entry);
  };
  for (size_t k = 0; k < n * n; ++k) {
    pp_[k] = pair_table_->row(prepare(*pair_table_, pr[k], pv[k]));
    pair_reach_ = std::max(pair_reach_, pp_[k].rupture_gap);
    if (k / n <= k % n)
      check(name(k / n) + " - " + name(k % n), pv[k] / std::pow(pr[k], 3), setup.particle_params);
  }
  pp_contact_.resize(n * n);
  for (size_t k = 0; k < n * n; ++k) pp_contact_[k] = pair_table_->force(pp_[k], 0.0);
  pw_contact_.resize(n);
  for (size_t a = 0; a < n; ++a) {
    pw_[a] = wall_table_->row(prepare(*wall_table_, wr[a], wv[a]));
    pw_contact_[a] = wall_table_->force(pw_[a], 0.0);
    wall_reach_ = std::max(wall_reach_, pw_[a].rupture_gap);
    check(name(a) + " - wall", wv[a] / std::pow(wr[a], 3), setup.wall_params);
  }
  if (!outside.empty()) {
    char head[200];
    std::snprintf(head, sizeof head,
                  "liquid bridges beyond their validity for %zu of %zu pairings (the closures hold "
                  "for V* = V/r_eff^3 <= %.2g, small pendular bridges); V* by pairing: ",
                  outside.size(), n * (n + 1) / 2 + n, liquid::kVstarValidityLimit);
    std::string w = head;
    for (size_t k = 0; k < outside.size(); ++k) w += (k ? ", " : "") + outside[k];
    for (size_t k = 0; k < footnotes.size(); ++k)
      w += (k ? "; [" : ". [") + std::string(1, char('a' + k)) + "] " + footnotes[k];
    warnings_.push_back(w);
  }
}

double BridgeCohesion::table_error() const {
  return std::max(pair_table_->max_relative_error(), wall_table_->max_relative_error());
}

BridgeCohesionDirect::BridgeCohesionDirect(const BridgeSetup& setup)
    : s_(setup), n_(setup.type_radius.size()) {
  const size_t n = n_;
  pair_reff_.resize(n * n);
  pair_v_.resize(n * n);
  pair_sc_.resize(n * n);
  wall_reff_.resize(n);
  wall_v_.resize(n);
  wall_sc_.resize(n);
  for (size_t a = 0; a < n; ++a) {
    for (size_t b = 0; b < n; ++b) {
      const size_t k = a * n + b;
      pair_reff_[k] = liquid::r_eff_pair(setup.type_radius[a], setup.type_radius[b]);
      pair_v_[k] = liquid::bridge_volume_pair(setup.type_liquid[a], setup.type_liquid[b],
                                              setup.bridge_fraction);
      pair_sc_[k] = liquid::rupture_gap(pair_reff_[k], pair_v_[k], setup.particle_params);
    }
    wall_reff_[a] = liquid::r_eff_wall(setup.type_radius[a]);
    wall_v_[a] = liquid::bridge_volume_wall(setup.type_liquid[a], setup.bridge_fraction);
    wall_sc_[a] = liquid::rupture_gap(wall_reff_[a], wall_v_[a], setup.wall_params);
  }
}

double BridgeCohesionDirect::pair_reach() const {
  return *std::max_element(pair_sc_.begin(), pair_sc_.end());
}
double BridgeCohesionDirect::wall_reach() const {
  return *std::max_element(wall_sc_.begin(), wall_sc_.end());
}

}  // namespace pellet
