// `pelletizer bridge`: the single-bridge probe's option parsing and CSV table (in pellet_cli,
// which the tests drive); bridge_probe.cpp adds printing and --plot.
#pragma once
#include <string>
#include <vector>

#include "liquid/bridge.hpp"

namespace pellet::liquid {

struct BridgeProbeOptions {
  double radius_a = 0;       // [m]
  double radius_b = 0;       // [m]; 0 with wall = true
  bool wall = false;         // --radius-b wall: sphere-wall bridge, r_eff = 2 radius_a
  double volume = 0;         // bridge liquid volume [m^3]
  std::vector<double> gaps;  // surface gaps [m], in the order given
  BridgeParams params;       // theta stored in rad
  std::string plot_path;     // empty: no plot
  bool help = false;
};

// Parses argv (argv[0] = "bridge"). Throws std::invalid_argument with a message naming the
// offending option for unknown options, missing or malformed values and out-of-range values
// (radius <= 0, volume <= 0, theta outside [0, 90) deg, gamma <= 0).
BridgeProbeOptions parse_bridge_probe_args(int argc, const char* const* argv);
std::string bridge_probe_help();

// One CSV row per gap, SI units. Geometry columns describe the toroidal meniscus (also for
// willett, which has no geometry of its own); beyond rupture (bridge = 0) they and the force
// are 0.
struct BridgeProbeRow {
  double gap, phi_deg, r1, r2, dP, force, rupture_gap, vstar, r_eff;
  int bridge;
};
std::vector<BridgeProbeRow> bridge_probe_rows(const BridgeProbeOptions& o,
                                              const std::vector<double>& gaps);
// Header + rows; warnings (closure validity) are not part of it.
std::string bridge_probe_csv(const std::vector<BridgeProbeRow>& rows);

}  // namespace pellet::liquid
