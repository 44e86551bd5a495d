// Walls: analytic half-spaces and triangulated meshes (the pan) in motion. A wall contact is
// reported as a unit normal (world frame, from the wall towards the particle centre), an
// overlap and the wall's velocity at the contact point. Mesh walls keep their CGAL AABB tree
// in the body frame; the particles' query points are moved into that frame each step.
//
// Candidate triangles per particle are found at rebuild time within r + wall_skin + reach and
// reused until a particle may have moved wall_skin relative to the mesh (translation plus the
// pan's rotation), so a step does no tree query at all.
#pragma once
#include <algorithm>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "core/particles.hpp"
#include "geometry/pan_motion.hpp"
#include "geometry/wall_mesh.hpp"

namespace pellet {

// Half-space wall: particles live where dot(x - point, normal) > 0.
struct PlaneWall {
  Vec3 point;
  Vec3 normal;  // unit
  uint16_t material = 0;
};

struct MeshWall {
  std::shared_ptr<const WallMesh> mesh;
  PanMotion motion;
  uint16_t material = 0;
};

// One wall contact as the force stage sees it.
struct WallHit {
  Vec3 normal;         // unit, world frame, wall -> particle
  Vec3 point;          // contact point on the wall, world frame (m)
  Vec3 wall_velocity;  // velocity of the wall material at `point` (m/s)
  double overlap;      // > 0 touching; <= 0 a gap of -overlap (only reported within `reach`)
  uint16_t wall;       // wall index: planes first, then meshes
  uint16_t material;
  bool behind;  // the centre is behind the mesh surface (a back-side push-back contact)
};

constexpr int kMaxWallHits = 8;

class WallSet {
 public:
  std::vector<PlaneWall> planes;
  std::vector<MeshWall> meshes;

  WallSet();
  ~WallSet();
  WallSet(const WallSet&);
  WallSet& operator=(const WallSet&);
  WallSet(WallSet&&) noexcept;
  WallSet& operator=(WallSet&&) noexcept;

  bool empty() const { return planes.empty() && meshes.empty(); }
  size_t num_walls() const { return planes.size() + meshes.size(); }

  // skin: how far beyond contact candidates are kept (m); reach: interaction range beyond
  // touching (largest wall bridge rupture gap; 0 when dry).
  void configure(double skin, double reach) {
    skin_ = skin;
    reach_ = reach;
    type_reach_.clear();
  }
  // Per particle type reach (e.g. the wall bridge's rupture gap of each size class).
  void configure(double skin, std::vector<double> type_reach) {
    skin_ = skin;
    type_reach_ = std::move(type_reach);
    reach_ = 0;
    for (double r : type_reach_) reach_ = std::max(reach_, r);
  }
  double reach_of(uint16_t type) const { return type_reach_.empty() ? reach_ : type_reach_[type]; }
  double skin() const { return skin_; }
  // Changes the skin, keeping the reach; the next step rebuilds the candidates.
  void set_skin(double skin) {
    skin_ = skin;
    x_build_.clear();
  }
  double reach() const { return reach_; }

  // Rebuilds the candidate triangles of every particle for the pose at time t.
  void build_candidates(const ParticleStore& p, double t);
  // True when some particle may have moved skin relative to a mesh since the last build.
  bool needs_rebuild(const ParticleStore& p, double t) const;
  // The same, given the largest squared world displacement since the last build (m^2).
  bool needs_rebuild_given(double max_d2, double t) const;
  // World positions at the last candidate build (empty before the first).
  const std::vector<Vec3>& positions_at_build() const { return x_build_; }

  // Particles that have candidate triangles (ascending); planes apply to all particles.
  const std::vector<uint32_t>& mesh_candidates() const { return near_; }
  // Index into mesh_candidates() of particle i, or -1. Between permute() and the next build:
  // its index at the last build (the rows of per-candidate wall history, core/wall_history.hpp).
  int64_t near_slot(size_t i) const { return i < near_slot_.size() ? near_slot_[i] : -1; }
  // Candidate triangles [first, second) of mesh m for the particle at `near_slot` (for tests
  // and diagnostics).
  std::pair<const uint32_t*, const uint32_t*> candidates(int64_t near_slot, size_t m) const {
    const size_t at = static_cast<size_t>(near_slot) * meshes.size() + m;
    return {cand_.data() + cand_start_[at], cand_.data() + cand_start_[at + 1]};
  }
  // Reorders the per-particle bookkeeping after the particles were permuted (new k = old order[k]).
  void permute(const std::vector<uint32_t>& order);

  // Computes the meshes' poses at time t; call once per step before hits().
  void prepare(double t);
  // Pose of mesh m at the prepared time.
  const PanPose& pose(size_t m) const { return poses_[m]; }
  // Wall hits of a particle (position x, radius r) at the prepared time; returns the count.
  // `near_slot` indexes mesh_candidates() (or -1 when the particle has no mesh candidates).
  // use_record (the stepper's, which always passes each slot's own particle): a mesh whose
  // candidates gave no contact at the slot's last recorded query is not queried again until
  // the particle has moved (body frame) the clearance sphere_contacts reported, which gives the
  // same count of 0; one whose query gave a lone front face contact gets it from the face alone
  // (WallMesh::face_contact) until the particle has moved the query's SingleFaceBound margin,
  // or has let go of the face. The result is the same bit for bit; each query made is recorded.
  int hits(const Vec3& x, double r, uint16_t type, int64_t near_slot, WallHit* out, int max,
           bool use_record = false) const;
  // True when hits(x, ..., near_slot, ..., use_record = true) would query no wall: the count is
  // 0 now and was at the last query, after which the stepper freed the slot's wall history
  // (scenes without planes only).
  bool quiet(const Vec3& x, int64_t near_slot) const;

  size_t builds() const { return builds_; }
  size_t memory_bytes() const;

  // Checkpoint hook (io/checkpoint.cpp): the candidate bookkeeping a resumed run needs to
  // continue bit for bit (the poses are recomputed by prepare()).
  struct Snapshot {
    double skin = 0, reach = 0;
    std::vector<double> type_reach;
    uint64_t builds = 0;
    double t_build = 0, rho_max = 0;
    std::vector<Vec3> x_build;
    std::vector<double> clearance;
    std::vector<Vec3> xq_body;
    std::vector<uint32_t> near;
    std::vector<int64_t> near_slot;
    std::vector<uint32_t> cand_start, cand;
  };
  Snapshot snapshot() const {
    return {skin_,
            reach_,
            type_reach_,
            builds_,
            t_build_,
            rho_max_,
            x_build_,
            clearance_,
            xq_body_,
            near_,
            std::vector<int64_t>(near_slot_.begin(), near_slot_.end()),
            cand_start_,
            cand_};
  }
  void restore(Snapshot s) {
    skin_ = s.skin;
    reach_ = s.reach;
    type_reach_ = std::move(s.type_reach);
    builds_ = static_cast<size_t>(s.builds);
    t_build_ = s.t_build;
    rho_max_ = s.rho_max;
    x_build_ = std::move(s.x_build);
    clearance_ = std::move(s.clearance);
    xq_body_ = std::move(s.xq_body);
    closest_tri_.assign(clearance_.size(), kNoHint);
    near_ = std::move(s.near);
    near_slot_.assign(s.near_slot.begin(), s.near_slot.end());
    cand_start_ = std::move(s.cand_start);
    cand_ = std::move(s.cand);
    quiet_.assign(near_.size() * meshes.size(), QuietQuery{});
  }

 private:
  double skin_ = 0, reach_ = 0;
  std::vector<double> type_reach_;
  size_t builds_ = 0;
  double t_build_ = 0;
  double rho_max_ = 0;         // largest |x - origin| at build (m)
  std::vector<Vec3> x_build_;  // world positions at the last build
  std::vector<double>
      clearance_;              // per particle & mesh: centre-mesh distance at its last query (m)
  std::vector<Vec3> xq_body_;  // per particle & mesh: body position at that query
  // Per particle & mesh: the triangle of the closest point at that query, the next distance
  // query's hint (WallMesh::distance; kNoHint before the first). A cache, not state: not in
  // the snapshot, and a restored set starts without hints (the distances are the same).
  static constexpr uint32_t kNoHint = 0xffffffffu;
  std::vector<uint32_t> closest_tri_;
  std::vector<uint32_t> near_;        // particles with candidates
  std::vector<int32_t> near_slot_;    // per particle: index into near_, or -1
  std::vector<uint32_t> cand_start_;  // CSR into cand_, one range per (near particle, mesh)
  std::vector<uint32_t> cand_;        // triangle indices
  std::vector<PanPose> poses_;        // per mesh, at the prepared time
  // Per (near particle, mesh): where the stepper's last full query was, and the squared
  // distance it may move from there before the next (-1: query). Within it the query's result
  // holds: no contact (face = kNoTriangle), or the one front face contact on triangle `face`
  // (WallMesh::face_contact; SingleFaceBound). Written by hits() with use_record (each near
  // slot by one thread, always with its own particle's radius and type); reset by every
  // candidate build.
  struct QuietQuery {
    Vec3 x_body;
    double clear2 = -1;
    uint32_t face = SingleFaceBound::kNoTriangle;
  };
  mutable std::vector<QuietQuery> quiet_;
};

}  // namespace pellet
