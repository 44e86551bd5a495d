#include "scene/diagnostics.hpp"

#include <cmath>
#include <sstream>

#include "geometry/stl.hpp"
#include "geometry/wall_mesh.hpp"
#include "scene/scene_build.hpp"

namespace pellet {

FrameStats frame_stats(System& s, std::vector<int32_t>* coordination, std::vector<int32_t>* bridges,
                       std::vector<int32_t>* wall) {
  FrameStats st;
  const ParticleStore& p = s.particles;
  const size_t n = p.size();
  if (coordination) coordination->assign(n, 0);
  if (bridges) bridges->assign(n, 0);
  if (wall) wall->assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (p.parked(i)) continue;  // inv_inertia 0: its 0 / 0 would make the sum NaN
    st.kinetic += 0.5 * p.mass[i] * norm2(p.v[i]);
    st.rotational += 0.5 * norm2(p.w[i]) / p.inv_inertia[i];
    st.potential -= p.mass[i] * dot(s.gravity, p.x[i]);
  }
  s.pairs.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
    const uint8_t state = s.pairs.state[k];
    if (state & kTouching) {
      ++st.contacts;
      const double d = p.radius[i] + p.radius[j] - norm(p.x[i] - p.x[j]);
      if (d > 0) st.elastic += 0.5 * s.contacts.pair(p.type[i], p.type[j]).kn * d * d;
      const double kt = s.contacts.pair(p.type[i], p.type[j]).kt;
      st.elastic += 0.5 * kt * norm2(s.pairs.spring[k]);
      if (coordination) ++(*coordination)[i], ++(*coordination)[j];
    }
    if (state & kBridgeAlive) {
      ++st.bridges;
      if (bridges) ++(*bridges)[i], ++(*bridges)[j];
    }
  });
  for (size_t i = 0; i < n; ++i) {
    const int64_t row = wall_history_row(s, i);
    if (row < 0) continue;
    const WallSlot* sl = s.wall_history.of(static_cast<size_t>(row));
    for (int k = 0; k < kWallSlots; ++k) {
      if (sl[k].state & kTouching) {
        ++st.wall_contacts;
        if (coordination) ++(*coordination)[i];
        if (wall) (*wall)[i] |= kWallTouching;
      }
      if (sl[k].state & kBridgeAlive) {
        if (bridges) ++(*bridges)[i];
        if (wall) (*wall)[i] |= kWallBridge;
      }
    }
  }
  return st;
}

std::vector<std::string> park_spilled(System& s, const GuardLimits& g) {
  std::vector<std::string> reports;
  if (!g.has_pan || s.walls.meshes.empty()) return reports;
  ParticleStore& p = s.particles;
  const PanPose pose = pan_pose_at(s.walls.meshes[0].motion, s.time);
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.parked(i)) continue;
    const Vec3 xb = pose.to_body(p.x[i]);
    const double m = p.radius[i];
    // Within 4 radii of the rim top, a centre beyond the wall's radius has gone over the edge.
    // Not only beyond radius + m: a wet particle that rolls over the edge can slide down the
    // outside of the wall held by its wall bridge, touching it (centre within radius + m), and
    // once below the band it would count as through the wall (check_guards).
    const bool beyond_wall = std::hypot(xb.x, xb.y) > g.pan_radius;
    if (!beyond_wall || xb.z <= g.box_hi.z - 4 * m) continue;
    std::ostringstream o;
    o << "particle id " << p.id[i] << " (radius " << m
      << " m) spilled over the rim at t = " << s.time << " s (body-frame position " << xb.x << ", "
      << xb.y << ", " << xb.z
      << " m); it is taken out of the run (parked, massless, far below the pan)";
    reports.push_back(o.str());
    park(p, i, g.origin);
  }
  return reports;
}

void park(ParticleStore& p, size_t i, const Vec3& origin) {
  p.park(i, origin + Vec3{0, 0, -100.0 - 0.05 * double(p.id[i])});
}

GuardLimits guard_limits(const Scene& sc, const BuiltScene& b) {
  GuardLimits g;
  g.max_overlap_ratio = sc.run.max_overlap;
  const double radius = b.bound_radius;
  const double v_rim = std::fabs(sc.pan.rpm) * 2 * 3.14159265358979323846 / 60 * radius;
  // Fastest plausible speed: the rim plus a free fall across the whole pan, times 10.
  g.max_speed = 10 * (v_rim + std::sqrt(2 * std::max(sc.run.gravity, 1.0) * 2 * radius) + 0.1);
  g.bound_radius = radius;
  g.origin = b.system.walls.meshes.empty() ? Vec3{} : b.system.walls.meshes[0].motion.origin;
  if (b.mesh) {
    const Aabb box = bounding_box(b.mesh->mesh());
    g.has_pan = true;
    g.box_lo = box.lo;
    g.box_hi = box.hi;
    for (const Vec3& v : b.mesh->mesh().vertices)
      g.pan_radius = std::max(g.pan_radius, std::hypot(v.x, v.y));
  }
  return g;
}

std::string check_guards(const System& s, const GuardLimits& g) {
  const ParticleStore& p = s.particles;
  std::ostringstream why;
  auto where = [&](size_t i) {
    std::ostringstream o;
    o << "particle id " << p.id[i] << " (radius " << p.radius[i] << " m) at step " << s.step
      << ", t = " << s.time << " s, position (" << p.x[i].x << ", " << p.x[i].y << ", " << p.x[i].z
      << ") m";
    return o.str();
  };
  const bool pan = g.has_pan && !s.walls.meshes.empty();
  const PanPose pose = pan ? pan_pose_at(s.walls.meshes[0].motion, s.time) : PanPose{};
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.parked(i)) continue;
    if (pan) {
      const Vec3 xb = pose.to_body(p.x[i]);
      const double m = p.radius[i];
      // Above the opening a particle may still fall back in; beside the pan it has left, over
      // the rim if it is above the rim top, through the wall if not.
      const bool outside_xy = std::hypot(xb.x, xb.y) > g.pan_radius + m;
      const bool above = outside_xy && xb.z > g.box_hi.z - 4 * m;  // went over the rim's edge
      const bool beside = (outside_xy && !above) || xb.z < g.box_lo.z - m;
      if (above || beside) {
        why << "guard: " << where(i) << " has left the pan: body-frame position (" << xb.x << ", "
            << xb.y << ", " << xb.z << ") m is "
            << (above ? "beside the pan, above its rim" : "outside the pan wall") << ".\n";
        if (above)
          why << "Likely cause: it spilled over the open rim (a cascade or a bounce threw it out). "
                 "Raise pan.rim_height, use a deeper pan STL, or lower the charge; "
                 "run.guards=false lets it go.";
        else
          why << "Likely cause: it tunnelled through the mesh (the wall overlap got deeper than "
                 "the "
                 "back-side push-back reaches): raise pan.kn or contact.kn, or lower run.dt.";
        return why.str();
      }
    }
    if (!isfinite(p.x[i]) || !isfinite(p.v[i]) || !isfinite(p.w[i])) {
      why << "guard: NaN/Inf in the state of " << where(i)
          << ".\nLikely cause: the time step is too large for the contact stiffness (dt = " << s.dt
          << " s). Use run.dt=auto or a smaller run.dt; switch off with run.guards=false.";
      return why.str();
    }
    const double speed = norm(p.v[i]);
    if (speed > g.max_speed) {
      why << "guard: speed " << speed << " m/s of " << where(i) << " exceeds " << g.max_speed
          << " m/s: the kinetic energy grows without a physical source (numerical instability).\n"
          << "Likely cause: dt = " << s.dt
          << " s too large for contact.kn; use run.dt=auto or a smaller run.dt.";
      return why.str();
    }
    if (norm(p.x[i] - g.origin) > g.bound_radius) {
      why << "guard: " << where(i) << " has left the pan's bounding region (radius "
          << g.bound_radius
          << " m around the pan origin).\nLikely cause: it tunnelled through the mesh (wall "
             "overlap deeper than the "
          << "mesh can push back: raise pan.kn or contact.kn, lower run.dt) or it was ejected by "
             "an instability.";
      return why.str();
    }
  }
  double worst = 0;
  uint32_t wi = 0, wj = 0;
  s.pairs.for_each_pair([&](uint32_t i, uint32_t j, uint32_t k) {
    if (!(s.pairs.state[k] & kTouching)) return;
    const double d = p.radius[i] + p.radius[j] - norm(p.x[i] - p.x[j]);
    const double ratio = d / std::min(p.radius[i], p.radius[j]);
    if (ratio > worst) worst = ratio, wi = i, wj = j;
  });
  if (worst > g.max_overlap_ratio) {
    why << "guard: overlap of " << worst << " x the smaller radius between particle ids "
        << p.id[wi] << " and " << p.id[wj] << " at step " << s.step << ", t = " << s.time
        << " s (limit run.max_overlap = " << g.max_overlap_ratio
        << ").\nLikely cause: contact.kn too soft for the impact speeds, or dt too large; raise "
           "contact.kn, "
        << "lower run.dt, or raise run.max_overlap.";
    return why.str();
  }
  return {};
}

SettleCheck settle_check(const System& s, const GuardLimits& g, double omega) {
  SettleCheck c;
  c.rim_speed = std::fabs(omega) * g.pan_radius;
  const ParticleStore& p = s.particles;
  double sum = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.parked(i)) continue;
    sum += norm2(p.v[i]);
    ++c.particles;
  }
  c.rms_speed = c.particles ? std::sqrt(sum / double(c.particles)) : 0;
  return c;
}

std::string settle_report(const SettleCheck& c, double t) {
  char line[512];
  if (c.settled()) {
    std::snprintf(
        line, sizeof line,
        "the pan starts to spin at t = %.4g s; the charge has settled (rms speed %.2g m/s, "
        "rim speed %.2g m/s)",
        t, c.rms_speed, c.rim_speed);
  } else {
    std::snprintf(line, sizeof line,
                  "warning: the charge is still moving when the pan starts to spin at t = %.4g s: "
                  "rms speed %.2g m/s, more than %.0f %% of the rim speed %.2g m/s. The settling "
                  "did not finish; raise particles.settle_time, or leave the start of the spinning "
                  "out of the analysis (pelletizer-viz --t-min)",
                  t, c.rms_speed, 100 * SettleCheck::kMaxRimFraction, c.rim_speed);
  }
  return line;
}

}  // namespace pellet
