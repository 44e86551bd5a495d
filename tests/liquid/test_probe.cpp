// `pelletizer bridge` option parsing and CSV (the library half in liquid/probe.*).
#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/probe.hpp"
#include "liquid/toroidal.hpp"

using namespace pellet::liquid;

namespace {
BridgeProbeOptions parse(std::vector<std::string> args) {
  args.insert(args.begin(), "bridge");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return parse_bridge_probe_args(int(argv.size()), argv.data());
}
std::string error_of(std::vector<std::string> args) {
  try {
    parse(args);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
const std::vector<std::string> kBase = {"--radius-a", "1e-3",  "--radius-b", "2e-3",
                                        "--volume",   "1e-11", "--gap",      "0,1e-5,2e-5"};
std::vector<std::string> with(std::vector<std::string> extra) {
  std::vector<std::string> a = kBase;
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
}  // namespace

TEST(Probe, ParsesOptions) {
  const BridgeProbeOptions o = parse(with({"--theta", "30", "--closure", "gorge", "--rupture",
                                           "lian", "--gamma", "0.05", "--plot", "f.png"}));
  EXPECT_DOUBLE_EQ(o.radius_a, 1e-3);
  EXPECT_DOUBLE_EQ(o.radius_b, 2e-3);
  EXPECT_FALSE(o.wall);
  EXPECT_DOUBLE_EQ(o.volume, 1e-11);
  ASSERT_EQ(o.gaps.size(), 3u);
  EXPECT_DOUBLE_EQ(o.gaps[2], 2e-5);
  EXPECT_NEAR(o.params.theta, kPi / 6, 1e-15);
  EXPECT_EQ(o.params.closure, Closure::Gorge);
  EXPECT_EQ(o.params.rupture, Rupture::Lian);
  EXPECT_DOUBLE_EQ(o.params.gamma, 0.05);
  EXPECT_EQ(o.plot_path, "f.png");
  const BridgeProbeOptions d = parse(kBase);  // defaults
  EXPECT_DOUBLE_EQ(d.params.gamma, 0.0725);
  EXPECT_EQ(d.params.theta, 0.0);
  EXPECT_EQ(d.params.closure, Closure::Toroidal);
  EXPECT_EQ(d.params.rupture, Rupture::ZeroSuction);
  const BridgeProbeOptions w =
      parse({"--radius-a", "1e-3", "--radius-b", "wall", "--volume", "1e-12", "--gap", "5e-6"});
  EXPECT_TRUE(w.wall);
  EXPECT_TRUE(parse({"--help"}).help);
  const std::string help = bridge_probe_help();
  for (const char* opt : {"--radius-a", "--radius-b", "--volume", "--gap", "--theta", "--gamma",
                          "--closure", "--rupture", "--plot", "[m^3]", "[N/m]", "[deg]", "0.0725"})
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
}

TEST(Probe, RejectsBadOptions) {
  EXPECT_NE(error_of(with({"--foo", "1"})).find("foo"), std::string::npos);
  EXPECT_NE(error_of({"--radius-a", "1e-3", "--radius-b", "1e-3", "--gap", "0", "--volume"})
                .find("volume"),
            std::string::npos);  // missing value
  EXPECT_NE(error_of({"--radius-b", "1e-3", "--volume", "1e-12", "--gap", "0"}).find("radius-a"),
            std::string::npos);  // missing required option
  EXPECT_NE(error_of(with({"--radius-a", "-1e-3"})).find("radius-a"), std::string::npos);
  EXPECT_NE(
      error_of({"--radius-a", "-1e-3", "--radius-b", "1e-3", "--volume", "1e-12", "--gap", "0"})
          .find("radius-a"),
      std::string::npos);
  EXPECT_NE(
      error_of({"--radius-a", "1e-3", "--radius-b", "floor", "--volume", "1e-12", "--gap", "0"})
          .find("radius-b"),
      std::string::npos);
  EXPECT_NE(
      error_of({"--radius-a", "1e-3", "--radius-b", "1e-3", "--volume", "-1e-12", "--gap", "0"})
          .find("volume"),
      std::string::npos);
  EXPECT_NE(error_of(with({"--theta", "90"})).find("theta"), std::string::npos);
  EXPECT_NE(error_of(with({"--theta", "-1"})).find("theta"), std::string::npos);
  EXPECT_NE(error_of(with({"--theta", "abc"})).find("theta"), std::string::npos);
  EXPECT_NE(error_of(with({"--closure", "fisher"})).find("closure"), std::string::npos);
  EXPECT_NE(error_of(with({"--rupture", "never"})).find("rupture"), std::string::npos);
  EXPECT_NE(error_of(with({"--gamma", "0"})).find("gamma"), std::string::npos);
  EXPECT_NE(error_of({"--radius-a", "1e-3", "--radius-b", "1e-3", "--volume", "1e-12", "--gap",
                      "0,,1e-5"})
                .find("gap"),
            std::string::npos);
  EXPECT_NE(
      error_of({"--radius-a", "1e-3", "--radius-b", "1e-3", "--volume", "1e-12", "--gap", "1e-5x"})
          .find("gap"),
      std::string::npos);
}

TEST(Probe, CsvColumnsAndRows) {
  BridgeProbeOptions o = parse({"--radius-a", "1e-3", "--radius-b", "1e-3", "--volume", "1e-11",
                                "--gap", "-1e-6,0,1e-5,1e-3"});
  const auto rows = bridge_probe_rows(o, o.gaps);
  const std::string csv = bridge_probe_csv(rows);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "gap,phi_deg,r1,r2,dP,force,rupture_gap,vstar,r_eff,bridge");
  int n = 0;
  while (std::getline(in, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 9) << line;
    ++n;
  }
  EXPECT_EQ(n, 4);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_NEAR(rows[1].vstar, 0.01, 1e-12);
  EXPECT_NEAR(rows[1].rupture_gap, 0.2154e-3, 1e-7);  // model.md's example in SI
  EXPECT_EQ(rows[0].force, rows[1].force);            // overlap: contact value
  EXPECT_GT(rows[1].force, rows[2].force);
  EXPECT_EQ(rows[2].bridge, 1);
  EXPECT_EQ(rows[3].bridge, 0);  // 1 mm > S_c
  EXPECT_EQ(rows[3].force, 0.0);
  EXPECT_GT(rows[1].dP, 0.0);
  EXPECT_NEAR(rows[1].force, 0.0725 * 1e-3 * solve_toroidal(0.01, 0, 0).force_eq1, 1e-12);
}
