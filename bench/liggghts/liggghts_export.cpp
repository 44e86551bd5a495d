// liggghts_export: one of our beds as a LIGGGHTS-PUBLIC 3.8 case, for side-by-side timing
// (bench/liggghts/README.md).
//   liggghts_export SCENE.cfg --bed CHECKPOINT --out DIR [--section.key=value ...]
//                   [--frame bench|checkpoint] [--skin S] [--steps N] [--warmup N]
//                   [--thermo N]
// Builds SCENE with the checkpoint's particles placed in it exactly as `pellet_bench SCENE
// --bed CHECKPOINT` does (particles.bed with particles.settle_time = 0: the bed's place, velocity
// and spin relative to the pan, put into the scene's pose at t = 0 with the pan spinning), and
// writes into DIR:
//   data.lmp     atom_style granular data file: one atom per particle in the pan (parked ones
//                left out), one atom type per size class (type = class + 1; the pan is type
//                n_classes + 1), Atoms (id type diameter density x y z) and Velocities
//                (id vx vy vz wx wy wz); ids are ours + 1
//   pan.stl      the pan mesh in world coordinates at the start pose (ASCII)
//   coeffs.in    fix property/global lines: kn, kt, gamman, gammat, coefficientFriction per
//                type pair, from the contact table our stepper uses
//   system.in    the LIGGGHTS set-up (units, box, pair style, wall, pan motion, integrator),
//                its settings as `index` variables that `-var NAME VALUE` overrides
//   in.bench     timing deck: --warmup steps, then --steps steps (one thermo line at each end)
//   in.check     validation deck: thermo every --thermo steps with kinetic and rotational
//                energy, particle contacts and particles on the wall
//   export.txt   what was exported: counts, per-type masses, the mapping of each type pair,
//                the pan pose and axis, and our kinetic energies of the exported state
// --frame checkpoint writes the checkpoint's particles and pan pose as they were at its time
// instead (world coordinates untouched; the pan's motion from the checkpoint): the state a
// resumed `pelletizer run` would continue from, not the one pellet_bench --bed times.
// LIGGGHTS has no liquid-bridge law: a wet scene is refused (add --liquid.water_content=0).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/pan_motion.hpp"
#include "geometry/stl.hpp"
#include "io/checkpoint.hpp"
#include "scene/diagnostics.hpp"
#include "scene/scene_build.hpp"
#include "scene/scene_config.hpp"

using namespace pellet;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string g6(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + path);
}

// Damping per unit effective mass, LIGGGHTS' gamma with absolute_damping off:
// eta = c sqrt(m* k) = m* gamma, gamma = c sqrt(k / m*).
double gamma_per_mass(double c, double k, double mstar) { return c * std::sqrt(k / mstar); }

struct Options {
  std::string scene, bed, out, frame = "bench";
  std::vector<std::string> overrides;
  double skin = 0;  // 0: the scene's pair-list skin
  long long steps = 1000, warmup = 2, thermo = 100;
};

long long parse_count(const std::string& opt, const std::string& v, long long min) {
  size_t used = 0;
  long long n = 0;
  try {
    n = std::stoll(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty())
    throw std::runtime_error(opt + ": '" + v + "' is not a number");
  if (n < min) throw std::runtime_error(opt + ": " + v + " is not >= " + std::to_string(min));
  return n;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) throw std::runtime_error(a + " needs a value");
      return argv[++k];
    };
    if (a == "--bed")
      o.bed = value();
    else if (a == "--out")
      o.out = value();
    else if (a == "--frame") {
      o.frame = value();
      if (o.frame != "bench" && o.frame != "checkpoint")
        throw std::runtime_error("--frame: '" + o.frame + "' is not bench or checkpoint");
    } else if (a == "--skin") {
      const std::string v = value();
      size_t used = 0;
      try {
        o.skin = std::stod(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v.size() || !(o.skin > 0) || !std::isfinite(o.skin))
        throw std::runtime_error("--skin: '" + v + "' is not a positive number (m)");
    } else if (a == "--steps")
      o.steps = parse_count(a, value(), 1);
    else if (a == "--warmup")
      o.warmup = parse_count(a, value(), 0);
    else if (a == "--thermo")
      o.thermo = parse_count(a, value(), 1);
    else if (a == "-h" || a == "--help") {
      std::printf(
          "usage: liggghts_export SCENE.cfg --bed CHECKPOINT --out DIR [--section.key=value ...]\n"
          "       [--frame bench|checkpoint] [--skin S] [--steps N] [--warmup N] [--thermo N]\n"
          "see bench/liggghts/README.md\n");
      std::exit(0);
    } else if (a.rfind("--particles.bed", 0) == 0 || a.rfind("--particles.settle_time", 0) == 0)
      // The bed is placed as pellet_bench --bed places it (settle_time = 0); in the checkpoint
      // frame the pan's motion comes from the checkpoint. Either way these keys do not apply.
      std::fprintf(stderr, "note: %s ignored (--bed sets particles.bed and settle_time = 0)\n",
                   a.c_str());
    else if (a.rfind("--", 0) == 0)
      o.overrides.push_back(a);
    else if (o.scene.empty())
      o.scene = a;
    else
      throw std::runtime_error("unexpected argument '" + a + "'");
  }
  if (o.scene.empty()) throw std::runtime_error("no scene file given");
  if (o.bed.empty()) throw std::runtime_error("--bed CHECKPOINT is required");
  if (o.out.empty()) throw std::runtime_error("--out DIR is required");
  return o;
}

struct Atom {
  int64_t id;
  int type;  // LIGGGHTS type, 1-based
  double d, rho;
  Vec3 x, v, w;
};

int run(const Options& o) {
  std::vector<std::string> ov = o.overrides;
  ov.push_back("--particles.bed=" + o.bed);
  ov.push_back("--particles.settle_time=0");
  const Scene sc = load_scene(o.scene, ov);
  if (sc.liquid.wet())
    throw std::runtime_error(
        "the scene is wet (liquid.water_content = " + g6(sc.liquid.water_content) +
        "); LIGGGHTS has no liquid-bridge law: add --liquid.water_content=0 (and run "
        "pellet_bench the same way)");
  BuiltScene b = build_scene(sc, true);
  set_pan_motion(b, true);
  const System& s = b.system;
  if (s.walls.meshes.size() != 1 || !s.walls.planes.empty())
    throw std::runtime_error("the scene has " + std::to_string(s.walls.meshes.size()) +
                             " mesh walls and " + std::to_string(s.walls.planes.size()) +
                             " plane walls; the exporter knows the pan alone");
  const int ntypes = s.contacts.n_types();
  const int wall_type = ntypes + 1;

  // The state to export: the bench's (the scene at t = 0 with the bed placed) or the
  // checkpoint's own.
  ParticleStore p;
  PanMotion motion;
  double t0 = 0;
  if (o.frame == "bench") {
    p = s.particles;
    motion = s.walls.meshes[0].motion;
    t0 = s.time;
  } else {
    io::CheckpointBed bed = io::load_checkpoint_bed(sc.particles.bed_resolved);
    p = std::move(bed.particles);
    motion = bed.meshes.at(0).motion;
    t0 = bed.time;
  }
  const PanPose pose = pan_pose_at(motion, t0);
  const double omega = motion.omega;  // rad/s, right-handed about the body axis
  const Vec3 axis = pose.dir_to_world({0, 0, 1});

  // Atoms, and the per-type masses the damping is derived from.
  std::vector<Atom> atoms;
  std::vector<double> type_mass(ntypes, 0), type_d(ntypes, 0);
  std::vector<size_t> type_count(ntypes, 0);
  size_t parked = 0;
  double ke_t = 0, ke_r = 0, mass_spread = 0;
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.parked(i)) {
      ++parked;
      continue;
    }
    const int t = p.type[i];
    if (t >= ntypes) throw std::runtime_error("particle of size class " + std::to_string(t));
    const double r = p.radius[i], m = p.mass[i];
    const double rho = m / (4.0 / 3.0 * kPi * r * r * r);
    if (type_count[t] == 0) {
      type_mass[t] = m;
      type_d[t] = 2 * r;
    } else {
      mass_spread = std::max(mass_spread, std::fabs(m - type_mass[t]) / type_mass[t]);
      if (std::fabs(2 * r - type_d[t]) > 1e-12 * type_d[t])
        throw std::runtime_error("size class " + std::to_string(t) +
                                 " holds spheres of two diameters; one LIGGGHTS type each needs "
                                 "uniform classes");
    }
    ++type_count[t];
    atoms.push_back({p.id[i] + 1, t + 1, 2 * r, rho, p.x[i], p.v[i], p.w[i]});
    ke_t += 0.5 * m * norm2(p.v[i]);
    ke_r += 0.5 * (0.4 * m * r * r) * norm2(p.w[i]);
    for (int c = 0; c < 3; ++c) {
      const double xc = c == 0 ? p.x[i].x : c == 1 ? p.x[i].y : p.x[i].z;
      (&lo.x)[c] = std::min((&lo.x)[c], xc - r);
      (&hi.x)[c] = std::max((&hi.x)[c], xc + r);
    }
  }
  if (atoms.empty()) throw std::runtime_error("no particle in the pan");
  if (mass_spread > 1e-12)
    throw std::runtime_error("masses within a size class differ by " + g6(mass_spread) +
                             " (relative); the per-type damping needs uniform spheres");
  for (int t = 0; t < ntypes; ++t)
    if (type_count[t] == 0) {  // empty class: its mass from the scene, for the coefficients
      type_d[t] = 2 * b.type_radius[t];
      type_mass[t] = b.type_mass[t];
    }

  // The pan in world coordinates at the start pose; the box holds it in every spin phase (the
  // body-frame bounding cylinder about the axis) and the bed, with the margin our runs use to
  // tell a particle that left the pan (scene_build.cpp, bound_radius).
  TriangleMesh mesh = b.mesh->mesh();
  double rcyl = 0, zb0 = INFINITY, zb1 = -INFINITY;
  for (Vec3& v : mesh.vertices) {
    rcyl = std::max(rcyl, std::hypot(v.x, v.y));
    zb0 = std::min(zb0, v.z);
    zb1 = std::max(zb1, v.z);
    v = pose.to_world(v);
  }
  mesh.source = "pelletizer_pan_world";
  const double dmax = *std::max_element(type_d.begin(), type_d.end());
  const double margin = 2 * dmax + 0.01;
  for (int c = 0; c < 3; ++c) {
    const double a = (&axis.x)[c];
    const double ext = rcyl * std::sqrt(std::max(0.0, 1 - a * a));
    const double o0 = (&pose.origin.x)[c] + a * zb0, o1 = (&pose.origin.x)[c] + a * zb1;
    (&lo.x)[c] = std::min((&lo.x)[c], std::min(o0, o1) - ext) - margin;
    (&hi.x)[c] = std::max((&hi.x)[c], std::max(o0, o1) + ext) + margin;
  }

  std::filesystem::create_directories(o.out);
  const std::string dir = o.out + "/";
  write_stl_ascii(mesh, dir + "pan.stl");

  // data.lmp
  {
    std::ostringstream d;
    d << "LIGGGHTS data file from liggghts_export (pelletizer bed " << sc.particles.bed_resolved
      << ", frame " << o.frame << ", t = " << g17(t0) << " s)\n\n";
    d << atoms.size() << " atoms\n" << wall_type << " atom types\n\n";
    d << g17(lo.x) << " " << g17(hi.x) << " xlo xhi\n";
    d << g17(lo.y) << " " << g17(hi.y) << " ylo yhi\n";
    d << g17(lo.z) << " " << g17(hi.z) << " zlo zhi\n\nAtoms\n\n";
    for (const Atom& a : atoms)
      d << a.id << " " << a.type << " " << g17(a.d) << " " << g17(a.rho) << " " << g17(a.x.x) << " "
        << g17(a.x.y) << " " << g17(a.x.z) << "\n";
    d << "\nVelocities\n\n";
    for (const Atom& a : atoms)
      d << a.id << " " << g17(a.v.x) << " " << g17(a.v.y) << " " << g17(a.v.z) << " " << g17(a.w.x)
        << " " << g17(a.w.y) << " " << g17(a.w.z) << "\n";
    write_text(dir + "data.lmp", d.str());
  }

  // coeffs.in: per type pair, row-major over types 1..wall_type. The wall row/column holds the
  // particle-wall values (m* = m of the particle); wall-wall is never used (the wall's own
  // values are repeated to keep the matrix valid).
  const ContactTable& ct = s.contacts;
  auto material = [&](int a, int c) -> const law::PairMaterial& {  // 0-based, ntypes = wall
    if (a == ntypes && c == ntypes) return ct.wall(0, 0);
    if (a == ntypes) return ct.wall(0, c);
    if (c == ntypes) return ct.wall(0, a);
    return ct.pair(a, c);
  };
  auto mstar = [&](int a, int c) {
    if (a == ntypes && c == ntypes) return type_mass[0];
    if (a == ntypes) return type_mass[c];
    if (c == ntypes) return type_mass[a];
    return type_mass[a] * type_mass[c] / (type_mass[a] + type_mass[c]);
  };
  bool clamp = true, clamp_mixed = false;
  {
    std::ostringstream kn, kt, gn, gt, mu;
    const int n = wall_type;
    kn << "fix m_kn all property/global kn peratomtypepair " << n;
    kt << "fix m_kt all property/global kt peratomtypepair " << n;
    gn << "fix m_gamman all property/global gamman peratomtypepair " << n;
    gt << "fix m_gammat all property/global gammat peratomtypepair " << n;
    mu << "fix m_mu all property/global coefficientFriction peratomtypepair " << n;
    for (int a = 0; a < n; ++a) {
      for (std::ostringstream* os : {&kn, &kt, &gn, &gt, &mu}) *os << " &\n   ";
      for (int c = 0; c < n; ++c) {
        const law::PairMaterial& m = material(a, c);
        const double ms = mstar(a, c);
        if (a == 0 && c == 0) clamp = m.clamp_attractive;
        clamp_mixed |= m.clamp_attractive != clamp;
        kn << " " << g17(m.kn);
        kt << " " << g17(m.kt);
        gn << " " << g17(gamma_per_mass(m.cn, m.kn, ms));
        gt << " " << g17(gamma_per_mass(m.ct, m.kt, ms));
        mu << " " << g17(m.mu);
      }
    }
    std::ostringstream f;
    f << "# Contact coefficients per atom-type pair (types 1.." << ntypes << ": size classes 0.."
      << ntypes - 1 << "; type " << wall_type
      << ": the pan), from the contact table pelletizer's stepper uses.\n"
         "# gamma = c sqrt(k / m*) (per unit effective mass, absolute_damping off): LIGGGHTS'\n"
         "# m* gamma equals our eta = c sqrt(m* k); m* of two uniform spheres, or of the\n"
         "# sphere for the wall. Written by liggghts_export; see bench/liggghts/README.md.\n";
    f << kn.str() << "\n"
      << kt.str() << "\n"
      << gn.str() << "\n"
      << gt.str() << "\n"
      << mu.str() << "\n";
    write_text(dir + "coeffs.in", f.str());
  }
  if (clamp_mixed)
    throw std::runtime_error(
        "contact.clamp_attractive differs between materials; LIGGGHTS' limitForce is global");

  // system.in and the two decks.
  const double skin = o.skin > 0 ? o.skin : s.pairs.skin();
  const double g = norm(s.gravity);
  const Vec3 gdir = g > 0 ? s.gravity * (1.0 / g) : Vec3{0, 0, -1};
  // fix move/mesh rotate takes a period (positive); a negative spin turns the axis round.
  const Vec3 rot_axis = omega < 0 ? -1.0 * axis : axis;
  const bool spinning = omega != 0;
  const std::string limit = clamp ? "on" : "off";
  {
    std::ostringstream f;
    f << "# LIGGGHTS-PUBLIC 3.8 set-up of a pelletizer bed (liggghts_export; "
         "bench/liggghts/README.md).\n"
         "# Settings are index variables: `liggghts -var skin 0.001 ...` overrides them.\n"
         "variable dt index "
      << g17(s.dt) << "\nvariable skin index " << g17(skin)
      << "\nvariable store index no\nvariable procs index \"* * *\"\n\n"
         "units si\natom_style granular\natom_modify map array\nboundary f f f\nnewton off\n"
         "communicate single vel yes\nprocessors ${procs}\n\nread_data data.lmp\n\n"
         "neighbor ${skin} bin\nneigh_modify delay 0 every 1 check yes\n\n"
         "include coeffs.in\n"
         "pair_style gran model hooke/stiffness tangential history limitForce "
      << limit
      << " tangential_damping on absolute_damping off\npair_coeff * *\n\ntimestep ${dt}\n"
         "fix grav all gravity "
      << g17(g) << " vector " << g17(gdir.x) << " " << g17(gdir.y) << " " << g17(gdir.z)
      << "\n\n# The pan: type " << wall_type
      << ", spun about its tilted axis through the bottom centre.\n"
         "fix pan all mesh/surface file pan.stl type "
      << wall_type
      << "\nfix wall all wall/gran model hooke/stiffness tangential history mesh n_meshes 1 "
         "meshes pan store_force ${store} limitForce "
      << limit << " tangential_damping on absolute_damping off\n";
    if (spinning)
      f << "fix spin all move/mesh mesh pan rotate origin " << g17(pose.origin.x) << " "
        << g17(pose.origin.y) << " " << g17(pose.origin.z) << " axis " << g17(rot_axis.x) << " "
        << g17(rot_axis.y) << " " << g17(rot_axis.z) << " period "
        << g17(2 * kPi / std::fabs(omega)) << "\n";
    else
      f << "# the pan rests (omega = 0 in the exported motion): no fix move/mesh\n";
    // Particles no longer in the pan, from the axis (fixed under the spin): the centre below the
    // bottom plane or beside the wall's outermost radius under the mouth (through the mesh), or
    // beside it above the mouth (over the rim). Reduced only when thermo prints them.
    const double r2 = rcyl * rcyl;
    f << "\nfix integrate all nve/sphere\n\n"
         "compute erot all erotate/sphere\n"
         "variable pan_zb atom (x-("
      << g17(pose.origin.x) << "))*(" << g17(axis.x) << ")+(y-(" << g17(pose.origin.y) << "))*("
      << g17(axis.y) << ")+(z-(" << g17(pose.origin.z) << "))*(" << g17(axis.z)
      << ")\nvariable pan_r2 atom (x-(" << g17(pose.origin.x) << "))^2+(y-(" << g17(pose.origin.y)
      << "))^2+(z-(" << g17(pose.origin.z)
      << "))^2-v_pan_zb^2\n"
         "variable out_wall atom (v_pan_zb<"
      << g17(zb0) << ")||((v_pan_r2>" << g17(r2) << ")&&(v_pan_zb<" << g17(zb1)
      << "))\nvariable out_rim atom (v_pan_r2>" << g17(r2) << ")&&(v_pan_zb>=" << g17(zb1)
      << ")\ncompute n_through all reduce sum v_out_wall\n"
         "compute n_over_rim all reduce sum v_out_rim\n";
    write_text(dir + "system.in", f.str());
  }
  {
    std::ostringstream f;
    f << "# Timing deck: " << o.warmup
      << " untimed steps (pellet_bench also runs two before it times), then the timed run;\n"
         "# its \"Loop time of T on P procs for N steps with K atoms\" line gives K N / T. The\n"
         "# thermo lines (start and end of each run) count the particles through the pan's wall\n"
         "# and over its rim (atoms that left the box are gone from the atom count).\n"
         "variable warmup index "
      << o.warmup << "\nvariable steps index " << o.steps
      << "\ninclude system.in\n"
         "thermo_style custom step atoms ke c_erot c_n_through c_n_over_rim cpu\n"
         "thermo_modify lost ignore norm no\nthermo ${steps}\n";
    if (o.warmup > 0) f << "run ${warmup}\n";
    f << "run ${steps}\n";
    write_text(dir + "in.bench", f.str());
  }
  {
    std::ostringstream f;
    f << "# Validation deck: energies and contacts every ${every} steps (thermo columns: step,\n"
         "# atoms, translational and rotational kinetic energy (J), particle-particle contacts,\n"
         "# particles touching the pan, particles through the pan's wall and over its rim).\n"
         "variable store index yes\nvariable steps index "
      << o.steps << "\nvariable every index " << o.thermo
      << "\ninclude system.in\n"
         "compute cnum all contact/atom\ncompute ncont all reduce sum c_cnum\n"
         "variable pp equal c_ncont/2\n"
         "variable onwall atom (f_force_wall[1]^2+f_force_wall[2]^2+f_force_wall[3]^2)>0\n"
         "compute nwall all reduce sum v_onwall\n"
         "thermo_style custom step atoms ke c_erot v_pp c_nwall c_n_through c_n_over_rim cpu\n"
         "thermo_modify lost ignore norm no\nthermo ${every}\n"
         "run ${steps}\n";
    write_text(dir + "in.check", f.str());
  }

  // export.txt
  {
    std::ostringstream f;
    f << "scene " << sc.source << "\nbed " << sc.particles.bed_resolved << "\nframe " << o.frame
      << "\ntime " << g17(t0) << "\natoms " << atoms.size() << "\nparked_skipped " << parked
      << "\ndt " << g17(s.dt) << "\nskin " << g17(skin) << "\nsteps " << o.steps << "\nwarmup "
      << o.warmup << "\nke_translational " << g17(ke_t) << "\nke_rotational " << g17(ke_r)
      << "\ngravity " << g17(s.gravity.x) << " " << g17(s.gravity.y) << " " << g17(s.gravity.z)
      << "\npan_origin " << g17(pose.origin.x) << " " << g17(pose.origin.y) << " "
      << g17(pose.origin.z) << "\npan_axis " << g17(axis.x) << " " << g17(axis.y) << " "
      << g17(axis.z) << "\npan_omega " << g17(omega) << "\npan_tilt_deg "
      << g17(motion.tilt * 180 / kPi) << "\npan_phase " << g17(motion.phase0 + motion.omega * t0)
      << "\npan_triangles " << mesh.triangles.size() << "\nlimitForce " << limit << "\nbox "
      << g17(lo.x) << " " << g17(hi.x) << " " << g17(lo.y) << " " << g17(hi.y) << " " << g17(lo.z)
      << " " << g17(hi.z) << "\n";
    for (int t = 0; t < ntypes; ++t)
      f << "type " << t + 1 << " class " << t << " diameter " << g17(type_d[t]) << " mass "
        << g17(type_mass[t]) << " count " << type_count[t] << "\n";
    f << "type " << wall_type << " the pan\n";
    f << "# pair: types, m*, kn, kt, c_n, c_t, eta_n = c_n sqrt(m* kn), gamman, gammat, mu\n";
    for (int a = 0; a <= ntypes; ++a)
      for (int c = a; c <= ntypes; ++c) {
        if (a == ntypes) continue;
        const law::PairMaterial& m = material(a, c);
        const double ms = mstar(a, c);
        f << "pair " << a + 1 << " "
          << (c == ntypes ? std::to_string(wall_type) + "(wall)" : std::to_string(c + 1))
          << " mstar " << g6(ms) << " kn " << g6(m.kn) << " kt " << g6(m.kt) << " cn " << g6(m.cn)
          << " ct " << g6(m.ct) << " eta_n " << g6(m.cn * std::sqrt(ms * m.kn)) << " gamman "
          << g6(gamma_per_mass(m.cn, m.kn, ms)) << " gammat " << g6(gamma_per_mass(m.ct, m.kt, ms))
          << " mu " << g6(m.mu) << "\n";
      }
    write_text(dir + "export.txt", f.str());
  }
  for (const std::string& w : b.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::printf(
      "liggghts_export: %zu atoms (%zu parked left out), %d types + the pan (type %d), dt = %.4g "
      "s, skin %.4g m, pan %zu triangles, %s frame (t = %.4g s); kinetic energy %.6g J + "
      "rotational %.6g J -> %s\n",
      atoms.size(), parked, ntypes, wall_type, s.dt, skin, mesh.triangles.size(), o.frame.c_str(),
      t0, ke_t, ke_r, o.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
