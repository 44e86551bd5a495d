#include "core/walls.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "core/reorder.hpp"
#include "geometry/wall_mesh.hpp"

namespace pellet {

WallSet::WallSet() = default;
WallSet::~WallSet() = default;
WallSet::WallSet(const WallSet&) = default;
WallSet& WallSet::operator=(const WallSet&) = default;
WallSet::WallSet(WallSet&&) noexcept = default;
WallSet& WallSet::operator=(WallSet&&) noexcept = default;

void WallSet::prepare(double t) {
  poses_.resize(meshes.size());
  for (size_t m = 0; m < meshes.size(); ++m) poses_[m] = pan_pose_at(meshes[m].motion, t);
}

bool WallSet::needs_rebuild(const ParticleStore& p, double t) const {
  if (meshes.empty()) return false;
  if (x_build_.size() != p.size()) return true;
  double d2 = 0;
  const int64_t n = static_cast<int64_t>(p.size());
#pragma omp parallel for schedule(static) reduction(max : d2)
  for (int64_t i = 0; i < n; ++i) d2 = std::max(d2, norm2(p.x[i] - x_build_[i]));
  return needs_rebuild_given(d2, t);
}

bool WallSet::needs_rebuild_given(double max_d2, double t) const {
  if (meshes.empty()) return false;
  double turn = 0;
  for (const auto& m : meshes) turn = std::max(turn, std::fabs(m.motion.omega) * (t - t_build_));
  // Body-frame displacement <= world displacement + rotation angle * distance from origin.
  // A triangle left out was farther than 2 r + skin + reach from the centre at the build (the
  // range of build_candidates); it reaches the contact range r + reach only after the centre
  // moved r + skin relative to the mesh, so a body displacement up to skin is safe.
  return std::sqrt(max_d2) + std::min(turn, 2.0) * rho_max_ > skin_;
}

void WallSet::build_candidates(const ParticleStore& p, double t) {
  ++builds_;
  prepare(t);
  const size_t n = p.size(), nm = meshes.size();
  x_build_ = p.x;
  t_build_ = t;
  near_.clear();
  near_slot_.assign(n, -1);
  cand_start_.assign(1, 0);
  cand_.clear();
  if (nm == 0) return;
  rho_max_ = 0;
  for (size_t m = 0; m < nm; ++m)
    for (size_t i = 0; i < n; ++i)
      if (p.mass[i] > 0)  // massless = parked out of the run (see scene/diagnostics.hpp)
        rho_max_ = std::max(rho_max_, norm(p.x[i] - meshes[m].motion.origin));
  const bool first = clearance_.size() != n * nm;
  if (first) {
    clearance_.assign(n * nm, -1.0);  // negative: query now
    xq_body_.assign(n * nm, Vec3{});
  }
  if (closest_tri_.size() != n * nm) closest_tri_.assign(n * nm, kNoHint);
  // Per particle and mesh: query the tree only when the particle may be within range, judged
  // from its clearance at its last query and its body-frame displacement since then.
  const int nthreads = omp_get_max_threads();
  std::vector<std::vector<uint32_t>> tri_buf(nthreads);
  std::vector<std::vector<uint32_t>> count_buf(nthreads);  // per near particle: nm counts
  std::vector<std::vector<uint32_t>> near_buf(nthreads);
  const int64_t nn = static_cast<int64_t>(n);
#pragma omp parallel
  {
    const int tid = omp_get_thread_num();
    std::vector<uint32_t> tris;
    std::vector<uint32_t> counts(nm);
#pragma omp for schedule(static)
    for (int64_t ii = 0; ii < nn; ++ii) {
      const size_t i = static_cast<size_t>(ii);
      // Range 2r + skin + reach: also keeps the triangles of a particle whose centre was pushed
      // up to r + skin behind the wall, so the back-side rule can push it back.
      const double range = 2 * p.radius[i] + skin_ + reach_of(p.type[i]);
      bool any = false;
      const size_t mark = tri_buf[tid].size();
      for (size_t m = 0; m < nm; ++m) {
        counts[m] = 0;
        const Vec3 xb = poses_[m].to_body(p.x[i]);
        double& clear = clearance_[i * nm + m];
        Vec3& xq = xq_body_[i * nm + m];
        if (clear >= 0 && clear - norm(xb - xq) > range) continue;  // still far from the mesh
        tris.clear();
        meshes[m].mesh->triangles_near(xb, range, tris, /*nearest_first=*/true);
        if (tris.empty()) {
          clear = meshes[m].mesh->distance(xb, &closest_tri_[i * nm + m]);
          xq = xb;
        } else {
          clear = 0;                                // query again at the next build
          closest_tri_[i * nm + m] = tris.front();  // the nearest: the hint once it leaves
          counts[m] = static_cast<uint32_t>(tris.size());
          tri_buf[tid].insert(tri_buf[tid].end(), tris.begin(), tris.end());
          any = true;
        }
      }
      if (any) {
        near_buf[tid].push_back(static_cast<uint32_t>(i));
        count_buf[tid].insert(count_buf[tid].end(), counts.begin(), counts.end());
      } else {
        tri_buf[tid].resize(mark);
      }
    }
  }
  // Static scheduling hands threads ascending index blocks: concatenating in thread order
  // keeps near_ ascending and the result independent of the thread count.
  for (int tid = 0; tid < nthreads; ++tid) {
    near_.insert(near_.end(), near_buf[tid].begin(), near_buf[tid].end());
    for (uint32_t c : count_buf[tid]) cand_start_.push_back(cand_start_.back() + c);
    cand_.insert(cand_.end(), tri_buf[tid].begin(), tri_buf[tid].end());
  }
  near_slot_.assign(n, -1);
  for (size_t k = 0; k < near_.size(); ++k) near_slot_[near_[k]] = static_cast<int32_t>(k);
  quiet_.assign(near_.size() * nm, QuietQuery{});
}

void WallSet::permute(const std::vector<uint32_t>& order) {
  const size_t nm = meshes.size();
  std::vector<bool> done;
  auto reorder = [&](auto& a, size_t per) { permute_rows_in_place(a, per, order, done); };
  reorder(clearance_, nm);
  reorder(xq_body_, nm);
  reorder(closest_tri_, nm);
  // near_slot_ is kept, permuted: until the next build it names each particle's previous
  // candidate slot (the stepper carries per-candidate wall history over with it).
  reorder(near_slot_, 1);
  near_.clear();
  cand_start_.assign(1, 0);
  cand_.clear();
  quiet_.clear();
  x_build_.clear();  // forces a candidate rebuild
}

int WallSet::hits(const Vec3& x, double r, uint16_t type, int64_t near_slot, WallHit* out, int max,
                  bool use_record) const {
  int count = 0;
  const double reach = reach_of(type);
  for (size_t k = 0; k < planes.size() && count < max; ++k) {
    const PlaneWall& w = planes[k];
    const double dist = dot(x - w.point, w.normal);
    const double overlap = r - dist;
    if (overlap <= -reach) continue;
    WallHit& h = out[count++];
    h.normal = w.normal;
    h.point = x - dist * w.normal;
    h.wall_velocity = {};
    h.overlap = overlap;
    h.wall = static_cast<uint16_t>(k);
    h.material = w.material;
    h.behind = false;
  }
  if (near_slot < 0) return count;
  const size_t nm = meshes.size();
  union ContactBuffer {  // uninitialised scratch
    WallContact c[kMaxWallHits];
    ContactBuffer() {}
  } buffer;
  WallContact* local = buffer.c;
  const double range = r + reach;
  QuietQuery* last =
      use_record && quiet_.size() == near_.size() * nm ? &quiet_[near_slot * nm] : nullptr;
  for (size_t m = 0; m < nm && count < max; ++m) {
    const uint32_t b = cand_start_[near_slot * nm + m], e = cand_start_[near_slot * nm + m + 1];
    if (b == e) continue;
    const PanPose& pose = poses_[m];
    const Vec3 xb = pose.to_body(x);
    const WallMesh& mesh = *meshes[m].mesh;
    int got = 0;
    const bool recorded = last && norm2(xb - last[m].x_body) < last[m].clear2;
    if (recorded && last[m].face == SingleFaceBound::kNoTriangle) continue;  // still no contact
    if (recorded && mesh.face_contact(xb, range, last[m].face, local)) {
      got = 1;  // still that face contact
    } else {
      double clear = 0;
      SingleFaceBound face;
      got =
          mesh.sphere_contacts(xb, range, cand_.data() + b, e - b, local,
                               std::min(kMaxWallHits, max - count), &clear, last ? &face : nullptr);
      if (last) {
        // 1 nm less than the bound: round-off in the transformed centre and in the tests is
        // some 1e-17 m, and the next query sees at most the bound's worth of motion.
        const double safe = (got == 0 ? clear : face.margin) - 1e-9;
        const bool holds = safe > 0 && (got == 0 || face.triangle != SingleFaceBound::kNoTriangle);
        last[m] = {xb, holds ? safe * safe : -1,
                   got == 0 ? SingleFaceBound::kNoTriangle : face.triangle};
      }
    }
    for (int c = 0; c < got; ++c) {
      WallHit& h = out[count++];
      h.normal = pose.dir_to_world(local[c].normal);
      h.point = pose.to_world(local[c].point);
      h.wall_velocity = pose.wall_velocity(h.point);
      h.overlap = local[c].overlap - reach;
      h.wall = static_cast<uint16_t>(planes.size() + m);
      h.material = meshes[m].material;
      h.behind = local[c].behind;
    }
  }
  return count;
}

bool WallSet::quiet(const Vec3& x, int64_t near_slot) const {
  const size_t nm = meshes.size();
  if (!planes.empty() || near_slot < 0 || quiet_.size() != near_.size() * nm) return false;
  const QuietQuery* last = &quiet_[near_slot * nm];
  for (size_t m = 0; m < nm; ++m) {
    if (cand_start_[near_slot * nm + m] == cand_start_[near_slot * nm + m + 1]) continue;
    if (last[m].face != SingleFaceBound::kNoTriangle) return false;  // a face contact
    if (!(norm2(poses_[m].to_body(x) - last[m].x_body) < last[m].clear2)) return false;
  }
  return true;
}

size_t WallSet::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(x_build_) + bytes(clearance_) + bytes(xq_body_) + bytes(closest_tri_) +
         bytes(near_) + bytes(near_slot_) + bytes(cand_start_) + bytes(cand_) + bytes(quiet_);
}

}  // namespace pellet
