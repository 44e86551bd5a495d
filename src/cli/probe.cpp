// Single-bridge probe: options and CSV (see probe.hpp).
#include "cli/probe.hpp"

#include <boost/program_options.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <sstream>
#include <stdexcept>

#include "liquid/toroidal.hpp"

namespace pellet::liquid {
namespace po = boost::program_options;

namespace {

po::options_description probe_options() {
  po::options_description d(
      "pelletizer bridge: static liquid-bridge force between two spheres or a sphere and a "
      "wall, printed as CSV (SI units)\nOptions");
  // clang-format off
  d.add_options()
    ("help,h", "print this help")
    ("radius-a", po::value<std::string>(), "radius of sphere a [m] (required)")
    ("radius-b", po::value<std::string>(), "radius of sphere b [m], or 'wall' (required)")
    ("volume", po::value<std::string>(), "bridge liquid volume [m^3] (required)")
    ("gap", po::value<std::string>(), "surface gap(s) [m], comma separated, e.g. 0,1e-5,2e-5; "
                                      "<= 0 (overlap) uses the contact value (required)")
    ("theta", po::value<std::string>()->default_value("0"), "contact angle [deg], in [0, 90)")
    ("gamma", po::value<std::string>()->default_value("0.0725"), "surface tension [N/m]")
    ("closure", po::value<std::string>()->default_value("toroidal"),
     "force closure: toroidal (paper eq. 1) | gorge | willett")
    ("rupture", po::value<std::string>()->default_value("zero-suction"),
     "rupture criterion: zero-suction (paper eq. 4) | lian")
    ("plot", po::value<std::string>(), "also draw force vs gap to this PNG (needs gnuplot)");
  // clang-format on
  return d;
}

double parse_number(const std::string& option, const std::string& text) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  while (used < text.size() && std::isspace(static_cast<unsigned char>(text[used]))) ++used;
  if (text.empty() || used != text.size() || !std::isfinite(v))
    throw std::invalid_argument("--" + option + ": '" + text + "' is not a number");
  return v;
}

}  // namespace

std::string bridge_probe_help() {
  std::ostringstream s;
  s << probe_options()
    << "\nOutput columns: gap [m], phi_deg [deg] (half-filling angle), r1, r2 [m] (meniscus "
       "radii of the toroid), dP [Pa] (suction, > 0 pulls), force [N] (attractive, >= 0), "
       "rupture_gap [m], vstar [-] (V / r_eff^3), r_eff [m] (2 Ra Rb / (Ra + Rb), 2 Ra for a "
       "wall), bridge (1 within the rupture gap, 0 beyond: force 0).\n";
  return s.str();
}

BridgeProbeOptions parse_bridge_probe_args(int argc, const char* const* argv) {
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv)  // skips argv[0]
                  .options(probe_options())
                  .run(),
              vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw std::invalid_argument(e.what());
  }
  BridgeProbeOptions o;
  if (vm.count("help")) {
    o.help = true;
    return o;
  }
  for (const char* req : {"radius-a", "radius-b", "volume", "gap"})
    if (!vm.count(req)) throw std::invalid_argument(std::string("--") + req + " is required");
  auto get = [&](const char* name) { return vm[name].as<std::string>(); };

  o.radius_a = parse_number("radius-a", get("radius-a"));
  if (!(o.radius_a > 0)) throw std::invalid_argument("--radius-a must be > 0 [m]");
  const std::string rb = get("radius-b");
  if (rb == "wall") {
    o.wall = true;
  } else {
    o.radius_b = parse_number("radius-b", rb);
    if (!(o.radius_b > 0)) throw std::invalid_argument("--radius-b must be > 0 [m] or 'wall'");
  }
  o.volume = parse_number("volume", get("volume"));
  if (!(o.volume > 0)) throw std::invalid_argument("--volume must be > 0 [m^3]");

  const std::string gaps = get("gap");
  size_t pos = 0;
  while (true) {
    const size_t comma = gaps.find(',', pos);
    o.gaps.push_back(parse_number("gap", gaps.substr(pos, comma - pos)));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }

  const double theta_deg = parse_number("theta", get("theta"));
  if (!(theta_deg >= 0 && theta_deg < 90))
    throw std::invalid_argument("--theta must be in [0, 90) deg");
  o.params.theta = theta_deg * kPi / 180;
  o.params.gamma = parse_number("gamma", get("gamma"));
  if (!(o.params.gamma > 0)) throw std::invalid_argument("--gamma must be > 0 [N/m]");

  const std::string cl = get("closure");
  if (!closure_from_name(cl, &o.params.closure))
    throw std::invalid_argument("--closure: '" + cl + "' is not one of " + kClosureNames);
  const std::string ru = get("rupture");
  if (!rupture_from_name(ru, &o.params.rupture))
    throw std::invalid_argument("--rupture: '" + ru + "' is not one of " + kRuptureNames);
  if (vm.count("plot")) {
    o.plot_path = get("plot");
    if (o.plot_path.empty()) throw std::invalid_argument("--plot needs a file name");
  }
  return o;
}

std::vector<BridgeProbeRow> bridge_probe_rows(const BridgeProbeOptions& o,
                                              const std::vector<double>& gaps) {
  const double r = o.wall ? r_eff_wall(o.radius_a) : r_eff_pair(o.radius_a, o.radius_b);
  const double vstar = o.volume / (r * r * r);
  const double s_c = rupture_gap(r, o.volume, o.params);
  std::vector<BridgeProbeRow> rows;
  rows.reserve(gaps.size());
  for (double gap : gaps) {
    BridgeProbeRow row{};
    row.gap = gap;
    row.rupture_gap = s_c;
    row.vstar = vstar;
    row.r_eff = r;
    row.bridge = gap <= s_c ? 1 : 0;
    if (row.bridge) {
      const ToroidalSolution t = solve_toroidal(vstar, gap / r, o.params.theta);
      if (t.exists) {
        row.phi_deg = t.phi * 180 / kPi;
        row.r1 = t.r1 * r;
        row.r2 = t.r2 * r;
        row.dP = t.dP * o.params.gamma / r;
      }
      row.force = bridge_force_direct(r, o.volume, gap, o.params);
    }
    rows.push_back(row);
  }
  return rows;
}

std::string bridge_probe_csv(const std::vector<BridgeProbeRow>& rows) {
  std::string out = "gap,phi_deg,r1,r2,dP,force,rupture_gap,vstar,r_eff,bridge\n";
  char buf[512];
  for (const BridgeProbeRow& r : rows) {
    std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d\n", r.gap,
                  r.phi_deg, r.r1, r.r2, r.dP, r.force, r.rupture_gap, r.vstar, r.r_eff, r.bridge);
    out += buf;
  }
  return out;
}

}  // namespace pellet::liquid
