#include "scene/scene_build.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <unordered_map>

#include "geometry/container_interior.hpp"
#include "geometry/mesh_frame.hpp"
#include "geometry/mesh_generators.hpp"
#include "geometry/stl.hpp"
#include "geometry/wall_mesh.hpp"
#include "io/checkpoint.hpp"
#include "liquid/bridge.hpp"
#include "scene/diagnostics.hpp"
#include "scene/scene_config.hpp"

namespace pellet {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Random sequential addition of spheres into the container's interior between the heights z0 and
// z1 of its body frame, largest first: a candidate is uniform in the interior's bounding box, kept
// when it overlaps no placed sphere (a hash grid of cell 4 r_min holds each in every cell it
// covers) and the interior holds it clear of the wall. Every placed particle is inside the
// container by construction.
void place_in_interior(const Scene& sc, BuiltScene& b, const ContainerInterior& interior, double z1,
                       bool closed) {
  const auto& ps = sc.particles;
  std::vector<int> order(ps.diameters.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = int(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int c) { return ps.diameters[a] > ps.diameters[c]; });
  const double rmin = *std::min_element(ps.diameters.begin(), ps.diameters.end()) / 2;
  const double cell = 4 * rmin, gap = 0.02 * rmin, wall_gap = 0.1 * rmin;
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  auto key = [&](int64_t i, int64_t j, int64_t k) {
    return (uint64_t(i + (1 << 20)) << 42) | (uint64_t(j + (1 << 20)) << 21) |
           uint64_t(k + (1 << 20));
  };
  auto ci = [&](double v) { return int64_t(std::floor(v / cell)); };
  std::vector<Vec3> pos;
  std::vector<double> rad;
  std::mt19937_64 rng(ps.seed);
  std::uniform_real_distribution<double> u01(0, 1);
  ParticleStore& p = b.system.particles;
  const PanPose pose0 = pan_pose_at(b.system.walls.meshes[0].motion, 0);
  const Aabb box = interior.bounds();
  const double z0 = interior.bottom();
  for (int cls : order) {
    const double r = ps.diameters[cls] / 2;
    for (int64_t n = 0; n < ps.counts[cls]; ++n) {
      bool placed = false;
      for (int attempt = 0; attempt < 20000 && !placed && z1 - r > z0 + r; ++attempt) {
        const Vec3 x{box.lo.x + r + (box.hi.x - box.lo.x - 2 * r) * u01(rng),
                     box.lo.y + r + (box.hi.y - box.lo.y - 2 * r) * u01(rng),
                     z0 + r + (z1 - z0 - 2 * r) * u01(rng)};
        bool free = true;
        for (int64_t i = ci(x.x - r - gap); i <= ci(x.x + r + gap) && free; ++i)
          for (int64_t j = ci(x.y - r - gap); j <= ci(x.y + r + gap) && free; ++j)
            for (int64_t k = ci(x.z - r - gap); k <= ci(x.z + r + gap) && free; ++k) {
              auto it = grid.find(key(i, j, k));
              if (it == grid.end()) continue;
              for (uint32_t o : it->second) {
                const double d = r + rad[o] + gap;
                if (norm2(x - pos[o]) < d * d) {
                  free = false;
                  break;
                }
              }
            }
        if (!free || !interior.holds(x, r + wall_gap)) continue;
        const uint32_t id = uint32_t(pos.size());
        pos.push_back(x);
        rad.push_back(r);
        for (int64_t i = ci(x.x - r); i <= ci(x.x + r); ++i)
          for (int64_t j = ci(x.y - r); j <= ci(x.y + r); ++j)
            for (int64_t k = ci(x.z - r); k <= ci(x.z + r); ++k) grid[key(i, j, k)].push_back(id);
        p.add(pose0.to_world(x), r, ps.density, uint16_t(cls));
        placed = true;
      }
      if (!placed) {
        std::string fitted;  // what did fit, largest first
        for (int c : order) {
          const int64_t got =
              c == cls ? n : (ps.diameters[c] > ps.diameters[cls] ? ps.counts[c] : 0);
          fitted += (fitted.empty() ? "" : ", ") + std::to_string(got) + " of " +
                    std::to_string(ps.counts[c]) + " of " + std::to_string(ps.diameters[c] * 1e3) +
                    " mm";
        }
        char region[200];
        std::snprintf(region, sizeof region,
                      "the container's interior from z = %.4g to %.4g m of the pan's frame (%.4g "
                      "m^3 in all, below its %s at %.4g m)",
                      z0, z1, interior.volume(), closed ? "lid" : "mouth", interior.top());
        throw SceneError((sc.source.empty() ? std::string("scene") : sc.source) +
                         ": the charge does not fit in " + region + ": could not place particle " +
                         std::to_string(n + 1) + " of diameter " +
                         std::to_string(ps.diameters[cls]) +
                         " m without overlap after 20000 tries. Placed: " + fitted +
                         (z1 < interior.top() ? ". Raise particles.fill_height or lower "
                                                "particles.counts"
                                              : ". Lower particles.counts: the fill reaches the "
                                                "container's top"));
      }
    }
  }
  // Ids in the order of the size classes as given (class 0 first), whatever the placement order.
  std::vector<uint32_t> by_class(p.size());
  for (size_t k = 0; k < by_class.size(); ++k) by_class[k] = uint32_t(k);
  std::stable_sort(by_class.begin(), by_class.end(),
                   [&](uint32_t a, uint32_t c) { return p.type[a] < p.type[c]; });
  p.permute(by_class);
  for (size_t k = 0; k < p.size(); ++k) p.id[k] = int64_t(k);
}

// Fills the container's interior from its bottom up to particles.fill_height, or (auto) to the
// height whose interior holds the charge's solid volume at a packing fraction of 0.2 plus two
// coarsest diameters; never above the mouth (an open pan) or the lid (a closed mesh).
void fill_interior(const Scene& sc, BuiltScene& b, bool closed) {
  const ContainerInterior interior(*b.mesh, closed);
  // The spin axis (x = y = 0 of the pan's frame) must run through the interior.
  bool axis_inside = false;
  for (int k = 1; k < 64 && !axis_inside; ++k)
    axis_inside = interior.contains(
        {0, 0, interior.bottom() + (interior.top() - interior.bottom()) * k / 64.0});
  if (!axis_inside)
    throw SceneError(sc.source +
                     ": the pan's axis (x = y = 0 in its frame) does not run "
                     "through the container's interior (" +
                     sc.pan.mesh_resolved +
                     "): set pan.mesh_axis and pan.mesh_origin "
                     "(pellet-mesh info FILE suggests them)");
  double solid = 0;
  for (size_t k = 0; k < b.type_mass.size(); ++k)
    solid += sc.particles.counts[k] * b.type_mass[k] / sc.particles.density;
  const double dmax = 2 * *std::max_element(b.type_radius.begin(), b.type_radius.end());
  double z1 = sc.particles.fill_height > 0 ? interior.bottom() + sc.particles.fill_height
                                           : interior.height_holding(solid / 0.2) + 2 * dmax;
  if (z1 > interior.top()) {
    if (sc.particles.fill_height > 0) {
      char w[200];
      std::snprintf(w, sizeof w,
                    "particles.fill_height = %g m reaches above the container's %s (%.4g m over "
                    "its bottom); the fill stops there",
                    sc.particles.fill_height, closed ? "lid" : "mouth",
                    interior.top() - interior.bottom());
      b.warnings.push_back(w);
    }
    z1 = interior.top();
  }
  place_in_interior(sc, b, interior, z1, closed);
}

// particles.bed: the particles of another run's checkpoint instead of a filling. Each keeps its
// id, size class, and its place, velocity and spin relative to the pan: from the bed's pan pose
// at the checkpoint's time into this scene's pose at t = 0 (another gradient angle or phase),
// with the pan's own motion taken out and this scene's put in (at rest while it settles). The
// masses and the liquid follow this scene's density and water. Parked particles stay parked.
void place_bed(const Scene& sc, BuiltScene& b) {
  const std::string& path = sc.particles.bed_resolved;
  auto g = [](double v) {
    char t[32];
    std::snprintf(t, sizeof t, "%g", v);
    return std::string(t);
  };
  auto fail = [&](const std::string& why) {
    throw BedError("particles.bed = " + sc.particles.bed + " (" + path + "): " + why);
  };
  io::CheckpointBed bed;
  try {
    bed = io::load_checkpoint_bed(path);
  } catch (const std::runtime_error& e) {
    fail(e.what());
  }
  if (bed.meshes.empty()) fail("the checkpoint has no pan (mesh wall) to place its bed from");
  const ParticleStore& q = bed.particles;
  const ParticleSpec& ps = sc.particles;
  std::vector<int64_t> count(ps.diameters.size(), 0);
  for (size_t k = 0; k < q.size(); ++k) {
    const size_t t = q.type[k];
    if (t >= ps.diameters.size())
      fail("particle id " + std::to_string(q.id[k]) + " is of size class " + std::to_string(t) +
           "; this scene has " + std::to_string(ps.diameters.size()) + " (particles.diameters)");
    if (std::fabs(2 * q.radius[k] - ps.diameters[t]) > 1e-12 * ps.diameters[t])
      fail("particle id " + std::to_string(q.id[k]) + " has diameter " + g(2 * q.radius[k]) +
           " m; this scene's size class " + std::to_string(t) + " has " + g(ps.diameters[t]) +
           " m (particles.diameters)");
    ++count[t];
  }
  for (size_t t = 0; t < count.size(); ++t)
    if (count[t] != ps.counts[t])
      fail("it holds " + std::to_string(count[t]) + " particles of size class " +
           std::to_string(t) + " (diameter " + g(ps.diameters[t]) +
           " m); particles.counts asks for " + std::to_string(ps.counts[t]));
  const PanPose from = pan_pose_at(bed.meshes[0].motion, bed.time);
  const PanPose to = pan_pose_at(b.system.walls.meshes[0].motion, 0);
  const Vec3 spin_to = b.settle_end > 0 ? Vec3{} : pan_pose_at(b.spinning, 0).omega_world;
  const Aabb box = b.mesh->bounds();
  ParticleStore& p = b.system.particles;
  size_t parked = 0, off_pan = 0;
  std::string first_off;
  for (size_t k = 0; k < q.size(); ++k) {
    const Vec3 xb = from.to_body(q.x[k]);
    const Vec3 x = to.to_world(xb);
    const Vec3 u = from.dir_to_body(q.v[k] - from.wall_velocity(q.x[k]));
    const Vec3 wb = from.dir_to_body(q.w[k] - from.omega_world);
    const size_t i =
        p.add(x, q.radius[k], ps.density, q.type[k],
              to.dir_to_world(u) + cross(spin_to, x - to.origin), to.dir_to_world(wb) + spin_to);
    p.id[i] = q.id[k];
    if (q.parked(k)) {
      park(p, i, to.origin);
      ++parked;
      continue;
    }
    // In this pan: within its bounds (above its mouth too: a heaped charge or a particle in
    // flight) and not into its wall by half its radius (the soft contacts of a bed under load
    // press in by up to some 10 %; a bed from another pan reaches through its wall).
    const double r = q.radius[k];
    const bool inside = xb.x >= box.lo.x - r && xb.x <= box.hi.x + r && xb.y >= box.lo.y - r &&
                        xb.y <= box.hi.y + r && xb.z >= box.lo.z - r;
    if (!inside || b.mesh->distance(xb) < 0.5 * r) {
      if (off_pan++ == 0) {
        char where[160];
        std::snprintf(where, sizeof where,
                      "particle id %lld at (%.4g, %.4g, %.4g) m in the pan's frame",
                      (long long)q.id[k], xb.x, xb.y, xb.z);
        first_off = where;
      }
    }
  }
  if (off_pan)
    fail(std::to_string(off_pan) +
         " of its particles lie outside this scene's pan or into its "
         "wall (first: " +
         first_off + "); the bed was made in a pan of " + std::to_string(bed.meshes[0].triangles) +
         " triangles, this one has " + std::to_string(b.mesh->triangle_count()));
  char note[400];
  std::snprintf(note, sizeof note,
                "particles: %zu from the bed %s (its t = %.4g s; %zu parked), placed as they lay "
                "in its pan, without contact history%s",
                q.size(), path.c_str(), bed.time, parked,
                b.settle_end > 0
                    ? "; the pan rests for particles.settle_time first (0 spins at once)"
                    : "; the pan spins from t = 0");
  b.notes.push_back(note);
}

}  // namespace

law::Damping contact_damping(const Scene& sc) {
  return sc.contact.damping == "exact_clamped" ? law::Damping::exact_clamped : law::Damping::model;
}

law::DashpotVelocity dashpot_velocity(const Scene& sc) {
  return sc.run.dashpot_velocity == "predicted" ? law::DashpotVelocity::predicted
                                                : law::DashpotVelocity::half_step;
}

bool scene_has_rolling(const Scene& sc) {
  return sc.contact.rolling_friction > 0 || sc.pan.rolling_friction > 0;
}

EpsdRolling scene_rolling(const Scene& sc, const BuiltScene& b) {
  const double wall =
      sc.pan.rolling_friction >= 0 ? sc.pan.rolling_friction : sc.contact.rolling_friction;
  return EpsdRolling(b.system.contacts, b.type_radius, b.type_mass, sc.contact.rolling_friction,
                     wall, sc.contact.rolling_damping);
}

void set_pan_motion(BuiltScene& b, bool spinning) {
  PanMotion m = b.spinning;
  if (!spinning) {  // at rest in the pose it starts to spin from, at settle_end
    m.phase0 = b.spinning.phase0 + b.spinning.omega * b.settle_end;
    m.omega = 0;
  }
  for (auto& mw : b.system.walls.meshes) mw.motion = m;
}

namespace {
// pan.mesh_axis and pan.mesh_origin: the mesh moved once into the body frame (axis +z, the
// bottom's centre at the origin). A mesh already there is left bit for bit as it is.
void place_mesh(const Scene& sc, TriangleMesh& mesh, std::vector<std::string>& notes) {
  const Vec3 axis = parse_mesh_axis(sc.pan.mesh_axis);
  const Aabb box = bounding_box(mesh);
  Vec3 origin;
  if (sc.pan.mesh_origin == "auto") {
    origin = auto_mesh_origin(mesh, axis);
    // Round-off of the centroid of a mesh already centred: no shift.
    if (norm(origin) <= 1e-9 * norm(box.hi - box.lo)) origin = {0, 0, 0};
  } else {
    origin = parse_mesh_point(sc.pan.mesh_origin) * sc.pan.mesh_scale;
  }
  const bool along_z = axis == Vec3{0, 0, 1};
  if (along_z && origin == Vec3{0, 0, 0}) return;
  move_to_body_frame(mesh, origin, axis);
  char text[300];
  std::snprintf(text, sizeof text,
                "pan: mesh moved into the pan's frame: its axis (%.4g, %.4g, %.4g) onto +z and "
                "the point (%.6g, %.6g, %.6g) m%s onto the origin",
                axis.x, axis.y, axis.z, origin.x, origin.y, origin.z,
                sc.pan.mesh_origin == "auto" ? " (pan.mesh_origin = auto)" : "");
  notes.push_back(text);
}

// A pan is open at the top: when its `open_edges` open edges all form one planar loop at the
// mesh's top (`box`), they are its mouth, not a hole, and get this note instead of read_stl's
// warning. Empty otherwise.
std::string pan_mouth_note(const TriangleMesh& mesh, const Aabb& box, size_t open_edges) {
  if (open_edges == 0) return {};
  const std::vector<EdgeLoop> loops = open_edge_loops(mesh);
  if (loops.size() != 1 || loops[0].vertex_count != open_edges || !loops[0].planar ||
      loops[0].centre.z < box.hi.z - 1e-6 * norm(box.hi - box.lo))
    return {};
  char text[160];
  std::snprintf(text, sizeof text,
                "pan: its %zu open edges form one planar loop at the top (radius %.4g m at z = "
                "%.4g m): the mouth",
                open_edges, loops[0].radius, loops[0].centre.z);
  return text;
}
}  // namespace

BuiltScene build_scene(const Scene& sc, bool place_particles) {
  BuiltScene b;
  System& s = b.system;
  // Pan mesh.
  TriangleMesh mesh;
  MeshReport report;  // of a pan read from a file (empty for a generated one)
  if (sc.pan.mesh.empty()) {
    mesh = make_pan(sc.pan.diameter, sc.pan.rim_height, sc.pan.segments,
                    std::max(2, sc.pan.segments / 16));
    b.notes.push_back("pan: generated flat pan " + std::to_string(sc.pan.diameter) + " m x " +
                      std::to_string(sc.pan.rim_height) + " m, " +
                      std::to_string(mesh.triangles.size()) + " triangles");
  } else {
    mesh = read_stl(sc.pan.mesh_resolved, sc.pan.mesh_scale, &report);
    b.notes.push_back("pan: " + sc.pan.mesh_resolved + ", " +
                      std::to_string(mesh.triangles.size()) + " triangles");
    place_mesh(sc, mesh, b.notes);
  }
  const Aabb box = bounding_box(mesh);
  const std::string mouth = pan_mouth_note(mesh, box, report.open_edges);
  for (const auto& w : report.warnings)
    if (mouth.empty() || w.find(" open edge(s) ") == std::string::npos) b.warnings.push_back(w);
  if (!mouth.empty()) b.notes.push_back(mouth);
  b.mesh = std::make_shared<const WallMesh>(std::move(mesh));

  // Motion: tilt by the gradient angle, spin at rpm after settling.
  b.spinning.tilt = sc.pan.tilt_deg * kPi / 180;
  b.spinning.omega = sc.pan.rpm * 2 * kPi / 60;
  b.settle_end = sc.particles.settle_time;
  b.spinning.phase0 = -b.spinning.omega * b.settle_end;
  b.end_time = b.settle_end + sc.run.duration;
  s.walls.meshes.push_back({b.mesh, b.spinning, 0});
  set_pan_motion(b, false);
  const Vec3 half = 0.5 * (box.hi - box.lo);
  b.bound_radius =
      norm(half) + norm(0.5 * (box.hi + box.lo)) +
      *std::max_element(sc.particles.diameters.begin(), sc.particles.diameters.end()) * 2 + 0.01;

  // Contact tables: one type per size class, one wall material (the pan).
  const auto& c = sc.contact;
  const double kt = c.kt > 0 ? c.kt : 2.0 / 7.0 * c.kn;
  const law::Damping damping = contact_damping(sc);
  const law::PairMaterial pm =
      law::make_material(c.kn, kt, c.restitution, c.friction, c.clamp_attractive, damping);
  const int ntypes = int(sc.particles.diameters.size());
  s.contacts = ContactTable(ntypes, 1, pm);
  const double wkn = sc.pan.kn > 0 ? sc.pan.kn : c.kn;
  const double wkt = sc.pan.kn > 0 ? (c.kt > 0 ? c.kt * wkn / c.kn : 2.0 / 7.0 * wkn) : kt;
  const law::PairMaterial wm = law::make_material(
      wkn, wkt, sc.pan.restitution > 0 ? sc.pan.restitution : c.restitution,
      sc.pan.friction >= 0 ? sc.pan.friction : c.friction, c.clamp_attractive, damping);
  for (int t = 0; t < ntypes; ++t) s.contacts.set_wall(0, t, wm);
  for (double d : sc.particles.diameters) {
    b.type_radius.push_back(d / 2);
    b.type_mass.push_back(sc.particles.density * 4.0 / 3.0 * kPi * std::pow(d / 2, 3));
  }
  s.gravity = {0, 0, -sc.run.gravity};

  // Time step (core/timestep.hpp, choose_timestep) and the damping for it.
  s.dashpot = dashpot_velocity(sc);
  s.dashpot_cap = sc.run.dashpot_cap;
  const TimestepChoice choice =
      choose_timestep(s.contacts, b.type_mass, true, sc.run.dt, sc.run.steps_per_contact, damping,
                      s.dashpot, sc.contact.discrete_damping, s.dashpot_cap);
  s.dt = choice.dt;
  b.timestep = choice.report;
  b.discrete_damping = choice.damping;
  if (choice.limited) {
    const TimestepReport& ts = b.timestep;
    const bool spin = ts.dt_packed_spin < ts.dt_packed;
    char note[300];
    std::snprintf(note, sizeof note,
                  "dt = auto: t_c / %g = %.3e s would be beyond the packed-bed stability limit%s; "
                  "dt = that limit, %.3e s = t_c / %.1f (%s)",
                  sc.run.steps_per_contact, ts.tc_min / sc.run.steps_per_contact,
                  spin ? " of the spins" : "", s.dt, ts.tc_min / s.dt,
                  (spin ? ts.packed_spin_pair : ts.packed_pair).c_str());
    b.notes.push_back(note);
  }
  if (scene_has_rolling(sc)) {
    b.timestep.dt_rolling = scene_rolling(sc, b).stable_dt(&b.timestep.rolling_pair);
    if (s.dt > b.timestep.dt_rolling) {
      char w[300];
      std::snprintf(w, sizeof w,
                    "dt = %.3e s is beyond the rolling spring's stability limit %.3e s (%s): the "
                    "rolling torques will oscillate; lower contact.rolling_friction or run.dt",
                    s.dt, b.timestep.dt_rolling, b.timestep.rolling_pair.c_str());
      b.warnings.push_back(w);
    }
  }
  for (const DiscreteDampingLine& l : b.discrete_damping)
    if (!l.derived) {
      char w[300];
      std::snprintf(w, sizeof w,
                    "contact.discrete_damping: at dt = %.3e s (w0 dt = %.3f) no damping gives %s "
                    "the law's restitution %.3f; the law's damping is kept (restitution %.3f). "
                    "Use a smaller run.dt",
                    s.dt, l.h, l.name.c_str(), l.target, l.e.mean);
      b.warnings.push_back(w);
    }
  const double rmin = *std::min_element(b.type_radius.begin(), b.type_radius.end());
  const double skin = sc.run.skin > 0 ? sc.run.skin : auto_skin(rmin, s.dt);
  s.pairs.configure(skin, 0);
  s.skin_speed_quantile = sc.run.skin_speed_quantile;
  // The wall candidates' skin does not follow dt: the candidate search is cheap per particle.
  const double wall_base = sc.run.skin > 0 ? sc.run.skin : 0.5 * rmin;
  s.walls.configure(std::max(4 * wall_base, 1e-3), 0);

  if (place_particles && !sc.particles.bed.empty()) {
    place_bed(sc, b);
  } else if (place_particles) {
    fill_interior(sc, b, !sc.pan.mesh.empty() && report.open_edges == 0);
  }
  if (place_particles && sc.particles.perturbation > 0)
    perturb_positions(s.particles, sc.particles.perturbation, sc.particles.seed ^ kPerturbSeed);
  if (place_particles)
    for (size_t i = 0; i < s.particles.size(); ++i)
      s.particles.liquid[i] = liquid::particle_liquid_volume(
          sc.liquid.water_content, s.particles.mass[i], sc.liquid.liquid_density);
  if (wall_history_per_particle(s.walls)) s.wall_history.resize(s.particles.size());
  return b;
}

void perturb_positions(ParticleStore& p, double size, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-size, size);
  for (Vec3& x : p.x) x += Vec3{u(rng), u(rng), u(rng)};
}

double auto_skin(double r_min, double dt) { return std::max(0.5 * r_min, 50.0 * dt); }

}  // namespace pellet
