#include "cli/accuracy.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <sstream>

#include "core/bridge_cohesion.hpp"
#include "core/clamped_damping.hpp"
#include "core/discrete_restitution.hpp"
#include "core/stepper.hpp"
#include "core/timestep.hpp"
#include "geometry/wall_mesh.hpp"
#include "io/atomic_file.hpp"
#include "liquid/bridge.hpp"
#include "liquid/bridge_table.hpp"
#include "liquid/young_laplace.hpp"
#include "scene/cell_speed.hpp"
#include "scene/diagnostics.hpp"
#include "scene/run.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"
#include "scene/scene_model.hpp"
#include "viz/plot.hpp"

namespace pellet {
namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kCoarseMinRadius = 3.5e-3;   // m, as viz::AnalysisOptions: the 8 and 16 mm classes
constexpr double kMaxHeightSampleDt = 1e-3;   // s of simulated time between max-height samples
constexpr double kFloorPerturbation = 1e-12;  // m: initial-position perturbation of the chaos floor
// Perturbed runs of the chaos floor, each with its own random offsets; the floor is the largest
// difference of one from the unperturbed run (one pair of chaotic runs can land close by luck).
constexpr int kFloorRuns = 3;
constexpr uint64_t kFloorSeed = 12345;     // run k draws with kFloorSeed + k
constexpr double kSpeedCell = 0.02;        // m: cells of the cell-speed field (model.md sec. 6)
constexpr double kSpeedHalfExtent = 0.16;  // m: as viz::AnalysisOptions (or the pan's radius)

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---- one in-process scene run ----

struct SceneResult {
  bool ok = false;
  std::string failure;  // guard diagnostic when !ok
  double dt = 0, steps_per_contact = 0, wall_s = 0;
  // Shortest contact; the tightest limit of a packed bed (core/timestep.hpp) and, with rolling
  // resistance, of the rolling spring (s).
  double tc_min = 0, dt_packed = 0;
  uint64_t steps = 0;
  size_t particles = 0;
  Vec3 com;                  // bed centre of mass at the end (m, world)
  double max_height = kNaN;  // mean over coarse particles of their max height in the spin (m)
  double energy = kNaN;      // kinetic + rotational + potential + elastic at the end (J)
  CellSpeedField cells;      // mean speed per pan-plane cell over the spin's samples (m/s)
  double pan_radius = 0;     // largest distance of a pan-mesh vertex from the axis (m)
  int escaped = 0;           // particles that left the pan's bounding region (excluded above)
};

// Guards as in a run, except that a particle leaving the pan is counted (and left out of the
// observables) instead of stopping the run: how many escape is itself a result of the ladder.
// Particles that spill over the rim are parked as in a run, and so counted as escaped.
template <class Cohesion, class Rolling>
void advance(BuiltScene& b, Stepper<Cohesion, Rolling>& st, GuardLimits limits, bool guards,
             double coarse_radius, SceneResult& r) {
  const double bound_radius = limits.bound_radius;
  limits.bound_radius = std::numeric_limits<double>::infinity();
  System& s = b.system;
  const double dt = s.dt;
  const int64_t settle_step = std::llround(b.settle_end / dt);
  const int64_t end_step = std::llround(b.end_time / dt);
  const int64_t sample_every = std::max<int64_t>(1, std::llround(kMaxHeightSampleDt / dt));
  std::vector<double> hmax(s.particles.size(), -std::numeric_limits<double>::infinity());
  // Every 1 ms of the spin: coarse max heights, and every particle still inside the bounding
  // region into the cell-speed field (the pan's tilted, non-spinning frame).
  auto sample = [&] {
    const ParticleStore& p = s.particles;
    const PanMotion pan = s.walls.meshes.empty() ? PanMotion{} : s.walls.meshes[0].motion;
    for (size_t i = 0; i < p.size(); ++i) {
      if (p.radius[i] >= coarse_radius)
        hmax[size_t(p.id[i])] = std::max(hmax[size_t(p.id[i])], p.x[i].z - pan.origin.z);
      if (norm(p.x[i] - limits.origin) <= bound_radius)
        r.cells.add(p.x[i], p.v[i], pan.tilt, pan.origin);
    }
  };
  const auto t0 = Clock::now();
  st.prime(s);
  for (;;) {
    const int64_t step = int64_t(s.step);
    if (step == settle_step) set_pan_motion(b, true);
    if (step >= settle_step) sample();
    if (step >= end_step) break;
    int64_t target = std::min(end_step, step + sample_every);
    if (step < settle_step) target = std::min(target, settle_step);
    st.run(s, uint64_t(target - step));
    // As run.cpp: a particle that went over the open rim is parked (far below the pan, so it
    // counts as escaped) instead of tripping the guard.
    park_spilled(s, limits);
    if (guards) {
      const std::string why = check_guards(s, limits);
      if (!why.empty()) {
        r.failure = why;
        r.wall_s = seconds_since(t0);
        return;
      }
    }
  }
  r.wall_s = seconds_since(t0);
  r.steps = s.step;
  const ParticleStore& p = s.particles;
  double m = 0;
  Vec3 c{};
  for (size_t i = 0; i < p.size(); ++i) {
    if (norm(p.x[i] - limits.origin) > bound_radius) {
      ++r.escaped;
      hmax[size_t(p.id[i])] = -std::numeric_limits<double>::infinity();
      continue;
    }
    m += p.mass[i];
    c += p.mass[i] * p.x[i];
  }
  r.com = m > 0 ? c / m : c;
  double hsum = 0;
  int hn = 0;
  for (double h : hmax)
    if (std::isfinite(h)) hsum += h, ++hn;
  r.max_height = hn > 0 ? hsum / hn : kNaN;
  const FrameStats fs = frame_stats(s, nullptr, nullptr);
  r.energy = fs.kinetic + fs.rotational + fs.potential + fs.elastic;
  r.ok = std::isfinite(r.energy);
}

// Runs the scene with dt = t_c / spc, rounded so that the settling ends on a step.
// perturb > 0: every initial position moved by a random offset of that size (m) in each
// coordinate, drawn with `seed`, and particle reordering off (a different summation order): the
// chaos floor.
SceneResult run_scene_in_process(const Scene& sc, double spc, double perturb = 0,
                                 uint64_t seed = kFloorSeed) {
  SceneResult r;
  r.steps_per_contact = spc;
  // dt = t_c / spc, given to the build so that it derives the damping at that dt
  // (contact.discrete_damping); t_c does not depend on dt.
  const double tc = build_scene(sc, false).timestep.tc_min;
  const double dt0 = tc / spc;
  const double span = sc.particles.settle_time > 0 ? sc.particles.settle_time
                                                   : sc.particles.settle_time + sc.run.duration;
  Scene pinned = sc;
  pinned.run.dt = span > 0 ? span / std::ceil(span / dt0 - 1e-9) : dt0;
  BuiltScene b = build_scene(pinned, true);
  System& s = b.system;
  // Cell-speed grid: viz's +-0.16 m, or the pan's radius (body frame) rounded up to a cell.
  double rim = 0;
  for (const Vec3& v : b.mesh->mesh().vertices) rim = std::max(rim, std::hypot(v.x, v.y));
  r.pan_radius = rim;
  r.cells = CellSpeedField(
      kSpeedCell, std::max(kSpeedHalfExtent, std::ceil(rim / kSpeedCell - 1e-6) * kSpeedCell));
  r.dt = s.dt;
  r.tc_min = b.timestep.tc_min;
  r.dt_packed = std::min({b.timestep.dt_packed, b.timestep.dt_packed_spin, b.timestep.dt_rolling});
  r.particles = s.particles.size();
  if (perturb > 0) {
    s.reorder_every = 0;
    perturb_positions(s.particles, perturb, seed);
  }
  const GuardLimits limits = guard_limits(sc, b);
  double coarse = kCoarseMinRadius;
  if (std::none_of(b.type_radius.begin(), b.type_radius.end(),
                   [](double x) { return x >= kCoarseMinRadius; }))
    coarse = *std::max_element(b.type_radius.begin(), b.type_radius.end());
  with_scene_stepper(sc, b, [&](auto& st) { advance(b, st, limits, sc.run.guards, coarse, r); });
  return r;
}

// ---- analytic join: head-on restitution ----

struct RestitutionResult {
  double restitution = kNaN;    // mean over the onset phases
  double analytic = kNaN;       // the law's exact restitution (law_restitution)
  double lo = kNaN, hi = kNaN;  // least and largest over them
  double wall_s = 0;            // per collision
};

// Onset phases per head-on rung: a contact begins at a random point of a step, and where it
// begins moves the restitution by O(dt / t_c) (Extreme.RestitutionOnsetPhaseSpreadShrinksWithDt),
// more than the bias of the mean that the dt ladder is to show; so each rung averages phases.
constexpr int kOnsetPhases = 16;

// Two spheres of radius r (the scene's smallest class) approach head-on at 0.5 m/s with the
// scene's normal law (clamped or not, its damping rule) and restitution e, the dashpot seeing
// `velocity`, the damping derived for that scheme at dt when `discrete` (as the scene would);
// the error is against the law's analytic restitution (law_restitution). Run once per onset
// phase (the start gap grows by (k + 1/2) / kOnsetPhases of the closing in one step; with the
// 2e-6 m start gap these are not the phases the damping was derived on).
RestitutionResult head_on(double r, double density, double kn, double e, double spc, bool clamp,
                          law::Damping damping, law::DashpotVelocity velocity, bool discrete,
                          bool cap) {
  const double v0 = 0.5;
  const law::PairMaterial mat = law::make_material(kn, 2.0 / 7.0 * kn, e, 0.5, clamp, damping);
  RestitutionResult res;
  res.analytic = law::law_restitution(mat);
  double sum = 0;
  res.lo = INFINITY, res.hi = -INFINITY;
  const auto t0 = Clock::now();
  for (int phase = 0; phase < kOnsetPhases; ++phase) {
    System s;
    s.contacts = ContactTable(1, 1, mat);
    s.gravity = {0, 0, 0};
    s.dashpot = velocity;
    s.dashpot_cap = cap;
    s.pairs.configure(0.2 * r, 0.0);
    s.particles.add({-r - 1e-6, 0, 0}, r, density, 0, {0.5 * v0, 0, 0});
    s.particles.add({r + 1e-6, 0, 0}, r, density, 0, {-0.5 * v0, 0, 0});
    const double mstar = s.particles.mass[0] / 2;
    s.dt = material_contact_duration(mat, mstar, damping) / spc;  // as dt = auto
    if (discrete)
      derive_discrete_damping(s.contacts, {s.particles.mass[0]}, false, s.dt, velocity, cap);
    const double shift = 0.5 * v0 * s.dt * (phase + 0.5) / kOnsetPhases;  // per sphere (m)
    s.particles.x[0].x -= shift;
    s.particles.x[1].x += shift;
    Stepper<NoCohesion> st;
    st.prime(s);
    bool touched = false;
    for (int it = 0; it < 1000000; ++it) {
      st.step(s);
      const bool touching = norm(s.particles.x[0] - s.particles.x[1]) < 2 * r;
      touched = touched || touching;
      if (touched && !touching) break;
    }
    const double restitution = (s.particles.v[1].x - s.particles.v[0].x) / v0;
    sum += restitution;
    res.lo = std::min(res.lo, restitution), res.hi = std::max(res.hi, restitution);
  }
  res.restitution = sum / kOnsetPhases;
  res.wall_s = seconds_since(t0) / kOnsetPhases;
  return res;
}

// ---- liquid-bridge closures ----

struct BridgeRow {
  std::string method;  // e.g. "table n=32"
  std::string curve;   // plot curve
  double cost_ns = kNaN;
  double err_vs_toroidal = kNaN, err_vs_exact = kNaN;  // max |F - F_ref| / F_ref(V*, 0)
  double mean_vs_toroidal = kNaN;
  int exact_points = 0;
};

struct BridgePoint {
  double vstar, s;
};

// Times `f` over the points until ~0.15 s have passed; ns per call.
double time_per_call(const std::vector<BridgePoint>& pts,
                     const std::function<double(const BridgePoint&)>& f, int max_calls = 1 << 22) {
  volatile double sink = 0;
  const auto t0 = Clock::now();
  long calls = 0;
  while (calls < max_calls) {
    double acc = 0;
    for (const auto& p : pts) acc += f(p);
    sink = sink + acc;
    calls += long(pts.size());
    if (seconds_since(t0) > 0.15) break;
  }
  (void)sink;
  return seconds_since(t0) / double(calls) * 1e9;
}

std::vector<BridgeRow> bridge_knob(const Scene& sc, std::vector<std::string>& notes) {
  liquid::BridgeParams tor;
  tor.gamma = 1;  // dimensionless: F = F* (r_eff = 1, V = V*)
  tor.theta = sc.liquid.contact_angle_deg * law::kPi / 180;
  tor.rupture = sc.liquid.rupture == "lian" ? liquid::Rupture::Lian : liquid::Rupture::ZeroSuction;
  liquid::BridgeParams gorge = tor, willett = tor;
  gorge.closure = liquid::Closure::Gorge;
  willett.closure = liquid::Closure::Willett;
  // V* of an equal pair of the scene's smallest class (f_b 2 w rho_s / rho_l 4/3 pi), and a
  // span around it, clipped to the closures' validity range.
  const double vpair = sc.liquid.bridge_fraction * 2 * sc.liquid.water_content *
                       sc.particles.density / sc.liquid.liquid_density * 4.0 / 3.0 * law::kPi;
  double vtop = vpair > 0 ? std::min(vpair, liquid::kVstarValidityLimit) : 0.05;
  const std::vector<double> vstars{vtop / 64, vtop / 16, vtop / 4, vtop};
  std::vector<BridgePoint> pts;
  for (double v : vstars) {
    const double sc_v = liquid::rupture_gap_star(v, tor);
    for (int k = 0; k < 12; ++k)
      pts.push_back({v, sc_v * (k + 0.37) / 12.0});  // off the table nodes
  }
  {
    char b[200];
    std::snprintf(
        b, sizeof b,
        "bridge closures: V* in {%.3g, %.3g, %.3g, %.3g} (V* of an equal pair of the scene: %.3g), "
        "12 gaps each in [0, S_c), theta = %.3g deg",
        vstars[0], vstars[1], vstars[2], vstars[3], vpair, sc.liquid.contact_angle_deg);
    notes.push_back(b);
  }
  // References: the direct toroidal solve and the exact Young-Laplace bridge (where it exists).
  std::vector<double> f_tor(pts.size()), f_exact(pts.size(), kNaN), f0_tor(pts.size()),
      f0_exact(pts.size(), kNaN);
  for (size_t k = 0; k < pts.size(); ++k) {
    f_tor[k] = liquid::force_star(pts[k].vstar, pts[k].s, tor);
    f0_tor[k] = liquid::force_star(pts[k].vstar, 0, tor);
    const liquid::ExactBridge ex = liquid::solve_exact(pts[k].vstar, pts[k].s, tor.theta);
    const liquid::ExactBridge ex0 = liquid::solve_exact(pts[k].vstar, 0, tor.theta);
    if (ex.exists && ex0.exists) f_exact[k] = ex.force, f0_exact[k] = ex0.force;
  }
  auto measure = [&](const std::string& method, const std::string& curve,
                     const std::function<double(const BridgePoint&)>& f, double cost_ns) {
    BridgeRow row;
    row.method = method;
    row.curve = curve;
    row.cost_ns = cost_ns;
    double emax = 0, esum = 0, xmax = 0;
    int nx = 0;
    for (size_t k = 0; k < pts.size(); ++k) {
      const double v = f(pts[k]);
      const double e = std::fabs(v - f_tor[k]) / f0_tor[k];
      emax = std::max(emax, e);
      esum += e;
      if (std::isfinite(f_exact[k])) {
        xmax = std::max(xmax, std::fabs(v - f_exact[k]) / f0_exact[k]);
        ++nx;
      }
    }
    row.err_vs_toroidal = emax;
    row.mean_vs_toroidal = esum / pts.size();
    row.err_vs_exact = nx > 0 ? xmax : kNaN;
    row.exact_points = nx;
    return row;
  };
  std::vector<BridgeRow> rows;
  const double vlo = vstars.front() / 1.5, vhi = vstars.back() * 1.5;
  for (int n : {8, 16, 32, 96}) {
    const liquid::BridgeTable t(tor, vlo, vhi, n, n);
    // The engine's path: per-bridge row (the V* stencil combined once, fixed while the bridge
    // lives), one 4-point interpolation along the gap per contact and step.
    std::vector<liquid::BridgeTable::Row> prep;
    for (const auto& p : pts) prep.push_back(t.row(t.prepare(1.0, p.vstar)));
    size_t idx = 0;
    auto f = [&](const BridgePoint& p) {
      const double v = t.force(prep[idx], p.s);
      idx = (idx + 1) % prep.size();
      return v;
    };
    const double ns = time_per_call(pts, f);
    idx = 0;
    rows.push_back(
        measure("toroidal table n=" + std::to_string(n), "toroidal table (n = 8..96)", f, ns));
  }
  auto direct = [](const liquid::BridgeParams& prm) {
    return [prm](const BridgePoint& p) { return liquid::force_star(p.vstar, p.s, prm); };
  };
  rows.push_back(measure("toroidal direct", "toroidal direct", direct(tor),
                         time_per_call(pts, direct(tor), 20000)));
  rows.push_back(
      measure("gorge direct", "gorge", direct(gorge), time_per_call(pts, direct(gorge), 20000)));
  {
    const liquid::BridgeTable t(gorge, vlo, vhi, 96, 96);
    auto f = [&](const BridgePoint& p) { return t.force_star(p.vstar, p.s); };
    rows.push_back(measure("gorge table n=96", "gorge", f, time_per_call(pts, f)));
  }
  rows.push_back(
      measure("willett", "willett", direct(willett), time_per_call(pts, direct(willett))));
  {
    auto f = [&](const BridgePoint& p) {
      const liquid::ExactBridge ex = liquid::solve_exact(p.vstar, p.s, tor.theta);
      return ex.exists ? ex.force : kNaN;
    };
    std::vector<BridgePoint> few(pts.begin(), pts.begin() + std::min<size_t>(pts.size(), 24));
    rows.push_back(
        measure("exact Young-Laplace", "exact Young-Laplace", f, time_per_call(few, f, 24)));
  }
  return rows;
}

// ---- report ----

struct Row {
  std::string knob, setting;
  double spc = kNaN, wall_s = kNaN, cost_ns = kNaN;
  double com_err = kNaN, height_err = kNaN, energy_err = kNaN;  // m, m, J
  double cell_err = kNaN;       // cell-speed field: relative L2 over cells occupied in both runs
  double rel_err = kNaN;        // restitution: |e - e_in| / e_in; bridges: force error vs toroidal
  double rel_err_exact = kNaN;  // bridges: force error vs exact Young-Laplace
  int escaped = 0;
  std::string status = "ok";
};

std::string num(double v, const char* fmt = "%.4g") {
  if (!std::isfinite(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v);
  return b;
}

std::string find_default_scene() {
  std::vector<fs::path> roots{fs::current_path()};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path())
      roots.push_back(p);
  for (const auto& r : roots)
    if (fs::exists(r / "cases" / "quick.cfg")) return (r / "cases" / "quick.cfg").string();
  throw SceneError(
      "pelletizer accuracy: no scene given and cases/quick.cfg not found from the current "
      "directory "
      "or the executable's; pass a scene file");
}

void plot(const viz::PlotSpec& spec, const fs::path& png, std::vector<std::string>& notes) {
  viz::PlotSpec s = spec;
  // Log axes: drop non-positive or non-finite points and empty curves.
  std::vector<viz::PlotSeries> kept;
  for (auto& ser : s.series) {
    viz::PlotSeries k = ser;
    k.x.clear();
    k.y.clear();
    for (size_t i = 0; i < ser.x.size(); ++i)
      if (ser.x[i] > 0 && ser.y[i] > 0 && std::isfinite(ser.x[i]) && std::isfinite(ser.y[i]))
        k.x.push_back(ser.x[i]), k.y.push_back(ser.y[i]);
    if (!k.x.empty()) kept.push_back(k);
  }
  s.series = kept;
  if (s.series.empty()) return;
  try {
    viz::plot_to_png(s, png.string());
  } catch (const std::exception& e) {
    notes.push_back(std::string("plot ") + png.filename().string() + " not written: " + e.what());
  }
}

// Observed order from consecutive errors of a ladder with ratio `ratio` between settings.
std::vector<double> orders(const std::vector<double>& err, const std::vector<double>& spc) {
  std::vector<double> p;
  for (size_t k = 0; k + 1 < err.size(); ++k)
    p.push_back(err[k] > 0 && err[k + 1] > 0
                    ? std::log(err[k] / err[k + 1]) / std::log(spc[k + 1] / spc[k])
                    : kNaN);
  return p;
}

}  // namespace

// The accuracy report's knobs share their runs and results: each measure_* step runs one knob
// and appends its rows, recommend() applies the rule, and write_* write the report. The rows go
// out in the order the steps ran.
constexpr double kRestitutionTolerance = 0.01;  // the recommendation's head-on criterion
struct AccuracyReport {
  const AccuracyOptions& opt;
  Clock::time_point t_all = Clock::now();
  std::string file;             // the scene file
  std::vector<std::string> ov;  // the report's overrides, then the user's
  Scene base;
  fs::path dir;
  std::vector<std::string> notes;
  std::vector<Row> rows;
  std::vector<double> ladder;  // steps per contact, ascending; the last is the reference
  double spc_default = 0;      // the scene's own run.steps_per_contact
  // The time-step ladder: one run per rung, and the rungs' errors below the reference.
  std::vector<SceneResult> res;
  std::vector<double> e_com, e_h, e_en, e_cell, spcs;
  bool old_scheme = false;  // the ladder again with the dashpots uncapped
  std::vector<Row> old_rows;
  Row floor_row;  // the chaos floor
  // Head-on restitution: per e the (wall, error) points, the errors, the spread over onset
  // phases ("t_c/5: lo..hi, ...") and the scene law's exact restitution.
  double e_scene = 0;
  bool clamp = true;
  law::Damping damping = law::Damping::model;
  std::map<double, std::vector<std::pair<double, double>>> rest_curves;
  std::map<double, std::vector<double>> rest_err;
  std::map<double, std::string> rest_spread;
  std::map<double, double> rest_analytic;
  std::vector<std::pair<double, double>> rest_curve_old;  // the scene's e, old scheme
  std::vector<Row> mesh_rows;                             // coarse against fine pan mesh
  std::vector<BridgeRow> brows;                           // the bridge closures
  // The recommendation and its rule's parts.
  double recommended = kNaN, bulk_spc = kNaN, rest_tol_spc = kNaN, packed_spc = kNaN;
  std::string why, bulk_why;

  explicit AccuracyReport(const AccuracyOptions& o);
  const SceneResult& ref() const { return res.back(); }
  void say(const std::string& m) const {
    if (!opt.quiet) std::fprintf(stderr, "%s\n", m.c_str());
  }
  Row ladder_row(const std::string& knob, const SceneResult& r) const;
  void measure_ladder();
  void measure_old_scheme();
  void note_fastest_cell();
  void measure_chaos_floor();
  void measure_restitution();
  void measure_mesh();
  void measure_bridges();
  void recommend();
  void write_csv() const;
  void write_plots();  // a plot that fails becomes a note
  void write_markdown() const;
};

AccuracyReport::AccuracyReport(const AccuracyOptions& o) : opt(o) {
  file = opt.scene_file.empty() ? find_default_scene() : opt.scene_file;
  // Shortened by default: 0.3 s of settling (quick.cfg's own: after 0.1 s the charge is still
  // falling and spinning it then threw a 2 mm sphere over the rim at one rung of the ladder) and
  // 0.2 s of spinning; the user's overrides come after.
  // One thread by default: timings of a ladder are compared with each other, and a second
  // thread spinning at OpenMP barriers on a busy machine makes them erratic.
  ov = {"--particles.settle_time=0.3", "--run.duration=0.2", "--run.threads=1",
        "--output.progress=false"};
  ov.insert(ov.end(), opt.overrides.begin(), opt.overrides.end());
  base = load_scene(file, ov);
  dir = opt.out_dir;
  fs::create_directories(dir);
  if (base.run.threads > 0) omp_set_num_threads(base.run.threads);
  ladder = opt.steps_per_contact;
  std::sort(ladder.begin(), ladder.end());
  ladder.erase(std::unique(ladder.begin(), ladder.end()), ladder.end());
  if (ladder.size() < 2)
    throw SceneError("pelletizer accuracy: the time-step ladder needs at least two settings");
  spc_default = base.run.steps_per_contact;
  e_scene = base.contact.restitution;
  clamp = base.contact.clamp_attractive;
  damping = contact_damping(base);
}

// A time-step rung's row: its errors against the reference.
Row AccuracyReport::ladder_row(const std::string& knob, const SceneResult& r) const {
  const SceneResult& ref = this->ref();
  Row row;
  row.knob = knob;
  row.setting = "dt = t_c/" + num(r.steps_per_contact, "%g") + " = " + num(r.dt, "%.3e") + " s";
  row.spc = r.steps_per_contact;
  row.wall_s = r.wall_s;
  row.escaped = r.escaped;
  if (r.ok) {
    row.com_err = norm(r.com - ref.com);
    row.height_err = std::fabs(r.max_height - ref.max_height);
    row.energy_err = std::fabs(r.energy - ref.energy);
    row.cell_err = cell_speed_rel_l2(r.cells, ref.cells);
  } else {
    row.status = "unstable";
  }
  return row;
}

void AccuracyReport::measure_ladder() {
  // ---- time step ladder ----
  for (double spc : ladder) {
    say("time step: dt = t_c / " + num(spc, "%g") + " ...");
    res.push_back(run_scene_in_process(base, spc));
    const SceneResult& r = res.back();
    say("  " + std::to_string(r.steps) + " steps of " + num(r.dt) + " s, " + num(r.wall_s, "%.2f") +
        " s wall" + (r.ok ? "" : " (STOPPED: " + r.failure + ")"));
  }
  if (!ref().ok)
    throw SceneError("pelletizer accuracy: the reference run (finest dt) failed: " + ref().failure);
  for (size_t k = 0; k < res.size(); ++k) {
    const SceneResult& r = res[k];
    Row row = ladder_row("time step", r);
    if (k + 1 == res.size()) row.status = "reference";
    if (k + 1 < res.size() && r.ok) {
      e_com.push_back(row.com_err);
      e_h.push_back(row.height_err);
      e_en.push_back(row.energy_err);
      e_cell.push_back(row.cell_err);
      spcs.push_back(r.steps_per_contact);
    }
    rows.push_back(row);
  }
}

void AccuracyReport::measure_old_scheme() {
  // ---- the same ladder with the dashpots uncapped (run.dashpot_cap = false) ----
  // Errors against the same reference (the scene's scheme at the finest dt, where the cap does
  // not bind): both schemes converge to the same solution.
  old_scheme = opt.old_scheme && base.run.dashpot_cap;
  if (old_scheme) {
    std::vector<std::string> o = ov;
    o.insert(o.end(), {"--run.dashpot_cap=false", "--run.force_dt=true"});
    const Scene old = load_scene(file, o);
    for (double spc : ladder) {
      if (spc == ladder.back()) continue;
      say("time step, dashpots uncapped: dt = t_c / " + num(spc, "%g") + " ...");
      const Row row = ladder_row("time step, dashpots uncapped", run_scene_in_process(old, spc));
      old_rows.push_back(row);
      rows.push_back(row);
    }
  }
}

void AccuracyReport::note_fastest_cell() {
  {
    // The field's error is an unweighted sum over cells: a few sparsely sampled cells crossed
    // by a fast particle can dominate it. The largest cell mean shows such outliers.
    const SceneResult& ref = this->ref();
    const std::vector<double> m = ref.cells.means();
    size_t kmax = 0;
    for (size_t k = 0; k < m.size(); ++k)
      if (std::isfinite(m[k]) && !(m[k] <= m[kmax])) kmax = k;
    if (ref.cells.occupied() > 0)
      notes.push_back(
          "cell speed, reference run: " + std::to_string(ref.cells.occupied()) +
          " cells occupied; largest cell mean " + num(m[kmax], "%.3g") +
          " m/s (cell centre x, y = " +
          num(ref.cells.x0() + (double(kmax % ref.cells.n()) + 0.5) * ref.cells.cell(), "%.2f") +
          ", " +
          num(ref.cells.x0() + (double(kmax / ref.cells.n()) + 0.5) * ref.cells.cell(), "%.2f") +
          " m, " + std::to_string(ref.cells.samples()[kmax]) + " samples); the pan rim moves at " +
          num(std::fabs(base.pan.rpm) * 2 * law::kPi / 60 * ref.pan_radius, "%.2f") + " m/s");
  }
}

void AccuracyReport::measure_chaos_floor() {
  // ---- chaos floor: the same run at the default dt with round-off-level perturbations ----
  if (opt.chaos_floor) {
    const SceneResult* b = nullptr;
    for (const auto& r : res)
      if (r.steps_per_contact == spc_default) b = &r;
    SceneResult b_own;
    if (!b) {
      b_own = run_scene_in_process(base, spc_default);
      b = &b_own;
    }
    floor_row.knob = "chaos floor";
    floor_row.setting = "largest of " + std::to_string(kFloorRuns) + " runs at dt = t_c/" +
                        num(spc_default, "%g") + ", positions +-1e-12 m, no reordering";
    floor_row.spc = spc_default;
    floor_row.com_err = floor_row.height_err = floor_row.energy_err = floor_row.cell_err = 0;
    double wall_sum = 0;
    for (int k = 0; k < kFloorRuns; ++k) {
      say("chaos floor " + std::to_string(k + 1) + "/" + std::to_string(kFloorRuns) +
          ": dt = t_c / " + num(spc_default, "%g") + ", positions perturbed by 1e-12 m ...");
      const SceneResult a =
          run_scene_in_process(base, spc_default, kFloorPerturbation, kFloorSeed + uint64_t(k));
      Row run;
      run.knob = "chaos floor run";
      run.setting = "seed " + std::to_string(kFloorSeed + uint64_t(k));
      run.spc = spc_default;
      run.wall_s = a.wall_s;
      run.escaped = a.escaped;
      wall_sum += a.wall_s;
      floor_row.escaped = std::max(floor_row.escaped, a.escaped);
      if (a.ok && b->ok) {
        run.com_err = norm(a.com - b->com);
        run.height_err = std::fabs(a.max_height - b->max_height);
        run.energy_err = std::fabs(a.energy - b->energy);
        run.cell_err = cell_speed_rel_l2(a.cells, b->cells);
        floor_row.com_err = std::max(floor_row.com_err, run.com_err);
        floor_row.height_err = std::max(floor_row.height_err, run.height_err);
        floor_row.energy_err = std::max(floor_row.energy_err, run.energy_err);
        floor_row.cell_err = std::max(floor_row.cell_err, run.cell_err);
      } else {
        run.status = floor_row.status = "unstable";
      }
      rows.push_back(run);
    }
    floor_row.wall_s = wall_sum / kFloorRuns;  // the cost of one run
    rows.push_back(floor_row);
  }
}

void AccuracyReport::measure_restitution() {
  // ---- analytic join: restitution against dt ----
  const double rmin =
      *std::min_element(base.particles.diameters.begin(), base.particles.diameters.end()) / 2;
  const law::DashpotVelocity velocity = dashpot_velocity(base);
  const bool discrete = base.contact.discrete_damping;
  std::vector<double> es{0.1, 0.5};
  if (std::find(es.begin(), es.end(), e_scene) == es.end()) es.push_back(e_scene);
  if (old_scheme)
    for (double spc : ladder) {
      const RestitutionResult r = head_on(rmin, base.particles.density, base.contact.kn, e_scene,
                                          spc, clamp, damping, velocity, discrete, false);
      Row row;
      row.knob = "restitution e=" + num(e_scene, "%g") + ", dashpots uncapped";
      row.setting = "dt = t_c/" + num(spc, "%g");
      row.spc = spc;
      row.wall_s = r.wall_s;
      row.rel_err = std::fabs(r.restitution - r.analytic) / r.analytic;
      rows.push_back(row);
      rest_curve_old.push_back({r.wall_s, row.rel_err});
    }
  for (double e : es) {
    for (double spc : ladder) {
      const RestitutionResult r = head_on(rmin, base.particles.density, base.contact.kn, e, spc,
                                          clamp, damping, velocity, discrete, base.run.dashpot_cap);
      rest_analytic[e] = r.analytic;
      Row row;
      row.knob = "restitution e=" + num(e, "%g");
      row.setting = "dt = t_c/" + num(spc, "%g");
      row.spc = spc;
      row.wall_s = r.wall_s;
      row.rel_err = std::fabs(r.restitution - r.analytic) / r.analytic;
      rows.push_back(row);
      rest_curves[e].push_back({r.wall_s, row.rel_err});
      rest_err[e].push_back(row.rel_err);
      std::string& spread = rest_spread[e];
      spread += (spread.empty() ? "" : ", ") + std::string("t_c/") + num(spc, "%g") + " " +
                num(r.lo, "%.4g") + ".." + num(r.hi, "%.4g");
    }
  }
}

void AccuracyReport::measure_mesh() {
  // ---- mesh: coarse vs fine pan STL at the default dt ----
  if (opt.mesh) {
    const fs::path meshes = fs::path(file).parent_path() / ".." / "geometry" / "meshes";
    const fs::path coarse = meshes / "pan_280x70_coarse.stl", fine = meshes / "pan_280x70_fine.stl";
    if (fs::exists(coarse) && fs::exists(fine)) {
      SceneResult mr[2];
      const fs::path paths[2] = {coarse, fine};
      for (int k = 0; k < 2; ++k) {
        // The ladder's run at the default dt is the coarse-mesh run when the scene uses that mesh.
        std::error_code ec;
        const SceneResult* same = nullptr;
        if (!base.pan.mesh_resolved.empty() && fs::equivalent(base.pan.mesh_resolved, paths[k], ec))
          for (const auto& r : res)
            if (r.steps_per_contact == spc_default) same = &r;
        if (same) {
          mr[k] = *same;
          continue;
        }
        std::vector<std::string> o = ov;
        o.push_back("--pan.mesh=" + fs::canonical(paths[k]).string());
        const Scene sc = load_scene(file, o);
        say("mesh: " + paths[k].filename().string() + " at dt = t_c / " + num(spc_default, "%g") +
            " ...");
        mr[k] = run_scene_in_process(sc, spc_default);
        say("  " + num(mr[k].wall_s, "%.2f") + " s wall");
      }
      for (int k = 0; k < 2; ++k) {
        Row row;
        row.knob = "mesh";
        row.setting = paths[k].filename().string();
        row.spc = spc_default;
        row.wall_s = mr[k].wall_s;
        row.escaped = mr[k].escaped;
        if (k == 1) row.status = "reference";
        if (mr[k].ok && mr[1].ok) {
          row.com_err = norm(mr[k].com - mr[1].com);
          row.height_err = std::fabs(mr[k].max_height - mr[1].max_height);
          row.energy_err = std::fabs(mr[k].energy - mr[1].energy);
          row.cell_err = cell_speed_rel_l2(mr[k].cells, mr[1].cells);
        } else {
          row.status = "unstable";
        }
        mesh_rows.push_back(row);
        rows.push_back(row);
      }
    } else {
      notes.push_back("mesh knob skipped: " + coarse.string() + " or " + fine.string() +
                      " not found");
    }
  }
}

void AccuracyReport::measure_bridges() {
  // ---- liquid-bridge closures ----
  if (opt.bridges) {
    say("liquid-bridge closures ...");
    brows = bridge_knob(base, notes);
    for (const auto& b : brows) {
      Row row;
      row.knob = "bridge closure";
      row.setting = b.method;
      row.cost_ns = b.cost_ns;
      row.rel_err = b.err_vs_toroidal;
      row.rel_err_exact = b.err_vs_exact;
      if (b.method == "toroidal direct") row.status = "reference";
      rows.push_back(row);
    }
  }
}

void AccuracyReport::recommend() {
  // ---- recommendation ----
  // Per criterion, the smallest steps per contact that meets it: the scene errors (centre of
  // mass, coarse max height) within twice the chaos floor (or, without a floor, within the
  // coarse-vs-fine mesh difference: finer steps buy nothing that a round-off perturbation or
  // the mesh would not change anyway), the head-on restitution of the scene's law (mean over
  // onset phases) within kRestitutionTolerance, and dt within the packed-bed stability limits
  // (beyond them a settled bed boils, whatever this scene's errors show). The recommendation
  // meets all three.
  {
    const SceneResult& ref = this->ref();
    double tol_com = kNaN, tol_h = kNaN;
    std::string tol_name;
    if (opt.chaos_floor && floor_row.status == "ok") {
      tol_com = 2 * floor_row.com_err, tol_h = 2 * floor_row.height_err;
      tol_name = "twice the chaos floor";
    } else if (mesh_rows.size() == 2 && mesh_rows[0].status == "ok") {
      tol_com = mesh_rows[0].com_err, tol_h = mesh_rows[0].height_err;
      tol_name = "the coarse-vs-fine mesh difference";
    }
    auto first = [](double& spc, double rung) {
      if (!std::isfinite(spc)) spc = rung;
    };
    for (size_t k = 0; k < ladder.size(); ++k) {
      // The reference itself meets the scene criterion (it is the finest the report knows).
      bool bulk_ok = true;
      if (k + 1 < ladder.size() && std::isfinite(tol_com)) {
        const Row& r = rows[k];
        bulk_ok = r.status == "ok" && r.com_err <= tol_com && r.height_err <= tol_h;
      }
      const double re = rest_err[e_scene][k];
      if (bulk_ok) first(bulk_spc, ladder[k]);
      if (re < kRestitutionTolerance) first(rest_tol_spc, ladder[k]);
      const bool packed_ok = res[k].dt <= res[k].dt_packed;
      if (packed_ok) first(packed_spc, ladder[k]);
      if (bulk_ok && re < kRestitutionTolerance && packed_ok) first(recommended, ladder[k]);
    }
    std::ostringstream o;
    if (!tol_name.empty()) {
      o << "scene errors (centre of mass " << num(tol_com, "%.3g") << " m, coarse max height "
        << num(tol_h, "%.3g") << " m) within " << tol_name;
      bulk_why = o.str();
      o << " and ";
    }
    o << "head-on restitution of the scene's law (e = " << num(e_scene, "%g") << ", "
      << (clamp ? "clamped" : "unclamped") << ": exactly " << num(rest_analytic[e_scene], "%.4g")
      << ", mean over onset phases) within " << num(100 * kRestitutionTolerance, "%g")
      << " % and dt within the packed-bed limits"
      << (scene_has_rolling(base) ? " and the rolling spring's" : "") << " (t_c / "
      << num(ref.tc_min / ref.dt_packed, "%.1f") << ")";
    why = o.str();
  }
}

void AccuracyReport::write_csv() const {
  // ---- CSV ----
  {
    std::ostringstream csv;
    csv << "knob,setting,steps_per_contact,wall_s,cost_ns,com_error_m,max_height_error_m,energy_"
           "error_J,cell_speed_rel_error,"
           "rel_error,rel_error_vs_exact,escaped,status\n";
    for (const auto& r : rows)
      csv << '"' << r.knob << "\",\"" << r.setting << "\"," << num(r.spc, "%g") << ','
          << num(r.wall_s, "%.6g") << ',' << num(r.cost_ns, "%.6g") << ',' << num(r.com_err, "%.6g")
          << ',' << num(r.height_err, "%.6g") << ',' << num(r.energy_err, "%.6g") << ','
          << num(r.cell_err, "%.6g") << ',' << num(r.rel_err, "%.6g") << ','
          << num(r.rel_err_exact, "%.6g") << ',' << r.escaped << ',' << r.status << '\n';
    io::write_text_atomically(dir / "accuracy.csv", csv.str());
  }
}

void AccuracyReport::write_plots() {
  // ---- plots ----
  auto scene_plot = [&](const char* name, const char* ylabel, double Row::*field) {
    viz::PlotSpec p;
    p.title = std::string("pelletizer accuracy: ") + ylabel + " against run time";
    p.xlabel = "wall-clock time of the run (s)";
    p.ylabel = ylabel;
    p.logx = p.logy = true;
    viz::PlotSeries dt{"time step (t_c/" + num(ladder.front(), "%g") + " .. t_c/" +
                           num(ladder[ladder.size() - 2], "%g") + " vs t_c/" +
                           num(ladder.back(), "%g") + ")",
                       {},
                       {}};
    for (size_t k = 0; k + 1 < res.size(); ++k)
      dt.x.push_back(rows[k].wall_s), dt.y.push_back(rows[k].*field);
    p.series.push_back(dt);
    if (!old_rows.empty()) {
      viz::PlotSeries old{"dashpots uncapped (same rungs)", {}, {}};
      for (const Row& r : old_rows) old.x.push_back(r.wall_s), old.y.push_back(r.*field);
      p.series.push_back(old);
    }
    if (mesh_rows.size() == 2)
      p.series.push_back(
          {"coarse mesh vs fine", {mesh_rows[0].wall_s}, {mesh_rows[0].*field}, "points"});
    if (opt.chaos_floor)
      p.series.push_back(
          {"chaos floor (largest of " + std::to_string(kFloorRuns) + " runs, 1e-12 m perturbation)",
           {floor_row.wall_s},
           {floor_row.*field},
           "points"});
    plot(p, dir / name, notes);
  };
  scene_plot("error_com.png", "bed centre-of-mass error (m)", &Row::com_err);
  scene_plot("error_max_height.png", "coarse max-height error (m)", &Row::height_err);
  scene_plot("error_energy.png", "total energy error (J)", &Row::energy_err);
  scene_plot("error_cell_speed.png", "cell-speed error (relative L2 over shared cells)",
             &Row::cell_err);
  {
    viz::PlotSpec p;
    p.title = "head-on restitution error against cost (dt = t_c/" + num(ladder.front(), "%g") +
              " .. t_c/" + num(ladder.back(), "%g") + ")";
    p.xlabel = "wall-clock time per collision (s)";
    p.ylabel = "|e - e_in| / e_in";
    p.logx = p.logy = true;
    for (auto& [e, pts] : rest_curves) {
      viz::PlotSeries s{"e = " + num(e, "%g"), {}, {}};
      for (auto& [x, y] : pts) s.x.push_back(x), s.y.push_back(y);
      p.series.push_back(s);
    }
    if (!rest_curve_old.empty()) {
      viz::PlotSeries s{"e = " + num(e_scene, "%g") + ", dashpots uncapped", {}, {}};
      for (auto& [x, y] : rest_curve_old) s.x.push_back(x), s.y.push_back(y);
      p.series.push_back(s);
    }
    plot(p, dir / "error_restitution.png", notes);
  }
  if (!brows.empty()) {
    for (int vs_exact = 0; vs_exact < 2; ++vs_exact) {
      viz::PlotSpec p;
      p.title = vs_exact ? "bridge force error against the exact Young-Laplace bridge"
                         : "bridge force error against the direct toroidal solve";
      p.xlabel = "cost per call (ns)";
      p.ylabel = "max |F - F_ref| / F_ref(contact)";
      p.logx = p.logy = true;
      std::vector<std::string> curves;
      for (const auto& b : brows)
        if (std::find(curves.begin(), curves.end(), b.curve) == curves.end())
          curves.push_back(b.curve);
      for (const auto& c : curves) {
        viz::PlotSeries s{c, {}, {}};
        for (const auto& b : brows)
          if (b.curve == c)
            s.x.push_back(b.cost_ns), s.y.push_back(vs_exact ? b.err_vs_exact : b.err_vs_toroidal);
        if (s.x.size() == 1) s.style = "points";
        p.series.push_back(s);
      }
      plot(p, dir / (vs_exact ? "error_bridge_vs_exact.png" : "error_bridge_vs_toroidal.png"),
           notes);
    }
  }
}

void AccuracyReport::write_markdown() const {
  // ---- Markdown ----
  const SceneResult& ref = this->ref();
  std::ostringstream md;
  md << "# Error against run time\n\n";
  md << "Scene: `" << file << "`, " << ref.particles << " particles, " << base.particles.settle_time
     << " s settling + " << base.run.duration << " s spinning"
     << (base.liquid.wet() ? " (wet, w = " + num(base.liquid.water_content, "%g") + ")" : " (dry)")
     << "; threads: " << omp_get_max_threads()
     << ". Whole report: " << num(seconds_since(t_all), "%.0f") << " s wall.\n\n";
  md << "Observables at the end of the run, against the reference (finest dt): the bed's centre of "
        "mass (m), the "
        "mean over the coarse particles (radius >= 3.5 mm) of their maximum height above the "
        "pan-bottom centre "
        "during the spin (m, sampled every 1 ms), and the total energy (kinetic + rotational + "
        "potential + "
        "elastic, J), and the cell-speed field of model.md sec. 6: the pan plane in the pan's "
        "tilted, non-spinning frame (looking along the axis) cut into "
     << num(kSpeedCell * 100, "%g") << " cm square cells, " << ref.cells.n() << " x "
     << ref.cells.n()
     << ", mean particle speed per cell over every particle (size classes pooled) and every 1 ms "
        "sample of the spin; its error is the relative L2 norm sqrt(sum (u - u_ref)^2 / sum "
        "u_ref^2) over the cells occupied in both runs (the reference occupies "
     << ref.cells.occupied()
     << "). Particles that left the pan's bounding region are counted "
        "('escaped') and left out of the centre of mass, the max height and the cell speeds (not "
        "of the energy); the run goes on. The *chaos floor* "
        "is the largest difference between the run at dt = t_c/"
     << num(spc_default, "%g") << " and " << kFloorRuns
     << " runs that differ from it only by a 1e-12 m perturbation of the initial positions "
        "(each its own random draw; rows 'chaos floor run') and the summation order (particle "
        "reordering off): a granular flow is chaotic, so differences below it are not a "
        "property of dt, and one pair of runs can land close by luck.\n\n";
  md << "| knob | setting | wall (s) | cost (ns/call) | CoM err (m) | max-height err (m) | energy "
        "err (J) | cell-speed err | rel. "
        "error | rel. error vs exact YL | escaped | status "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows)
    md << "| " << r.knob << " | " << r.setting << " | " << num(r.wall_s, "%.3g") << " | "
       << num(r.cost_ns, "%.3g") << " | " << num(r.com_err, "%.3g") << " | "
       << num(r.height_err, "%.3g") << " | " << num(r.energy_err, "%.3g") << " | "
       << num(r.cell_err, "%.3g") << " | " << num(r.rel_err, "%.3g") << " | "
       << num(r.rel_err_exact, "%.3g") << " | " << r.escaped << " | " << r.status << " |\n";
  md << "\nRestitution: two spheres of the scene's smallest class head-on at 0.5 m/s, k_n = "
     << base.contact.kn << " N/m, with the scene's normal law: "
     << (clamp ? "the dashpot clamped (no attraction), " : "the dashpot unclamped, ")
     << (damping == law::Damping::exact_clamped ? "contact.damping = exact_clamped"
                                                : "model.md's damping factor")
     << "; the error is against that law's exact restitution (core/clamped_damping.hpp):";
  for (const auto& [e, exact] : rest_analytic)
    md << " e = " << num(e, "%g") << " gives " << num(exact, "%.4g") << ";";
  md << (clamp && damping == law::Damping::model
             ? " the clamp raises e by a dt-independent amount (contact.damping = exact_clamped "
               "removes it)."
             : "")
     << " Where in a step a contact begins moves its restitution by O(dt / t_c) "
        "(Extreme.RestitutionOnsetPhaseSpreadShrinksWithDt), so each rung runs "
     << kOnsetPhases
     << " onset phases and its error is that of their mean; over the phases the restitution "
        "spreads:";
  for (const auto& [e, spread] : rest_spread)
    md << " e = " << num(e, "%g") << ": " << spread << ";";
  md << "\n";
  md << "Bridge closures: force error relative to the reference's contact force (gap 0) at the "
        "same V*, max over "
        "the sample points; 'rel. error' against the direct toroidal solve, the last error column "
        "against the "
        "exact Young-Laplace bridge (liquid::solve_exact, points where it converges).\n\n";
  md << "## Observed convergence order (time step)\n\n"
        "p = ln(err_k / err_k+1) / ln(spc_k+1 / spc_k) for consecutive rungs (the last rung's "
        "error is measured "
        "against a reference only one rung finer, so its order is biased high).\n\n"
        "| observable |";
  for (size_t k = 0; k + 1 < ladder.size(); ++k)
    md << ' ' << num(ladder[k], "%g") << "->" << num(ladder[k + 1], "%g") << " |";
  md << "\n|---|";
  for (size_t k = 0; k + 1 < ladder.size(); ++k) md << "---|";
  md << '\n';
  auto order_row = [&](const char* name, const std::vector<double>& err,
                       const std::vector<double>& s) {
    md << "| " << name << " |";
    const std::vector<double> p = orders(err, s);
    for (size_t k = 0; k + 1 < ladder.size(); ++k)
      md << ' ' << (k < p.size() ? num(p[k], "%.2f") : "") << " |";
    md << '\n';
  };
  order_row("centre of mass", e_com, spcs);
  order_row("coarse max height", e_h, spcs);
  order_row("total energy", e_en, spcs);
  order_row("cell speed", e_cell, spcs);
  for (const auto& [e, err] : rest_err)
    order_row(("restitution e = " + num(e, "%g")).c_str(), err, ladder);
  md << "\n## Recommended steps per contact\n\n";
  if (std::isfinite(recommended))
    md << "**" << num(recommended, "%g") << "** (rule: the smallest with " << why
       << "). The scene used run.steps_per_contact = " << num(spc_default, "%g") << ".\n";
  else
    md << "None of the ladder satisfies the rule (" << why << "); use the finest.\n";
  auto rung = [&](double spc) { return std::isfinite(spc) ? num(spc, "%g") : "none"; };
  md << "\n| criterion | smallest steps per contact |\n|---|---|\n";
  if (!bulk_why.empty()) md << "| " << bulk_why << " | " << rung(bulk_spc) << " |\n";
  md << "| head-on restitution within " << num(100 * kRestitutionTolerance, "%g") << " % | "
     << rung(rest_tol_spc) << " |\n"
     << "| dt within the packed-bed stability limits (a settled bed beyond them rattles or boils) "
        "| "
     << rung(packed_spc) << " |\n";
  md << "\nPlots: error_com.png, error_max_height.png, error_energy.png, error_cell_speed.png "
        "(error against wall-clock time of the run), error_restitution.png (per collision), "
        "error_bridge_vs_toroidal.png, "
        "error_bridge_vs_exact.png "
        "(against ns per call).\n";
  for (const auto& n : notes) md << "\nNote: " << n << '\n';
  io::write_text_atomically(dir / "accuracy.md", md.str());
}

int run_accuracy(const AccuracyOptions& opt) {
  AccuracyReport a(opt);
  a.measure_ladder();
  a.measure_old_scheme();
  a.note_fastest_cell();
  a.measure_chaos_floor();
  a.measure_restitution();
  a.measure_mesh();
  a.measure_bridges();
  a.recommend();
  a.write_csv();
  a.write_plots();
  a.write_markdown();
  a.say("recommended steps per contact: " + num(a.recommended, "%g"));
  a.say("report: " + (a.dir / "accuracy.md").string() + ", " + (a.dir / "accuracy.csv").string());
  return 0;
}

int accuracy_main(int argc, char** argv) {
  AccuracyOptions opt;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&](const std::string& name) -> std::string {
      if (a.size() > name.size() && a[name.size()] == '=') return a.substr(name.size() + 1);
      if (k + 1 >= argc) throw SceneError(name + " needs a value");
      return argv[++k];
    };
    auto is = [&](const std::string& name) { return a == name || a.rfind(name + "=", 0) == 0; };
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: pelletizer accuracy [SCENE.cfg] [--out DIR] [--steps 5,10,14,20,40,80] "
          "[--no-mesh] [--no-floor]\n"
          "                           [--no-bridges] [--no-old-scheme] [--quiet] "
          "[--section.key=value ...]\n\n"
          "Error against run time: runs the scene (default cases/quick.cfg, shortened to\n"
          "--particles.settle_time=0.3 --run.duration=0.2 --run.threads=1; override as usual) over "
          "a ladder of time steps\n"
          "dt = t_c / steps (the finest the reference), the same ladder with the dashpots\n"
          "uncapped (run.dashpot_cap = false; --no-old-scheme leaves it out), the coarse and\n"
          "fine pan meshes, head-on restitution and the liquid-bridge closures, and writes "
          "DIR/accuracy.csv,\n"
          "DIR/accuracy.md and PNG plots (default DIR: out/accuracy).\n");
      return 0;
    }
    if (is("--out"))
      opt.out_dir = value("--out");
    else if (is("--steps")) {
      opt.steps_per_contact.clear();
      std::stringstream ss(value("--steps"));
      std::string item;
      while (std::getline(ss, item, ',')) {
        try {
          opt.steps_per_contact.push_back(std::stod(item));
        } catch (const std::exception&) {
          throw SceneError("--steps: '" + item + "' is not a number");
        }
        if (!(opt.steps_per_contact.back() >= 2))
          throw SceneError("--steps: each value must be >= 2");
      }
    } else if (a == "--no-mesh")
      opt.mesh = false;
    else if (a == "--no-floor")
      opt.chaos_floor = false;
    else if (a == "--no-bridges")
      opt.bridges = false;
    else if (a == "--no-old-scheme")
      opt.old_scheme = false;
    else if (a == "--quiet")
      opt.quiet = true;
    else if (a.rfind("--", 0) == 0)
      opt.overrides.push_back(a);
    else if (opt.scene_file.empty())
      opt.scene_file = a;
    else
      throw SceneError("unexpected argument '" + a + "' (one scene file only)");
  }
  return run_accuracy(opt);
}

}  // namespace pellet
