// Checkpoint file layout (all native byte order, checked by the endianness marker):
//   header, 48 bytes:
//     char[8] "PELLETCK", u32 version, u32 0x01020304, u32 sizeof(double), u32 sizeof(Vec3),
//     u32 kWallSlots, u32 0 (reserved), u64 payload bytes, u64 FNV-1a 64 of the payload
//   payload: tagged sections META SCEN SYST PART SCRA NLST WHST WALL "END "; a vector is a u64
//     element count followed by the raw elements.
// The writer streams the payload (no in-memory copy of the state) and patches the header at the
// end; the reader verifies size and checksum in a first pass, parses into temporaries in a second
// and commits to the System only when everything checked out.
#include "io/checkpoint.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <type_traits>

#include "geometry/wall_mesh.hpp"
#include "io/atomic_file.hpp"

namespace pellet::io {
namespace {

constexpr char kMagic[8] = {'P', 'E', 'L', 'L', 'E', 'T', 'C', 'K'};
// Version 2: the wall history of a scene without plane walls has one row per mesh candidate
// (core/wall_history.hpp); version 1 files (one row per particle) are converted on load.
// Version 3: the pair list's extra skins (NeighborList::extra_skin) follow x_at_build; a file
// of version 1 or 2 has none (its lists were built without).
// Version 4: the contact model's own history (NeighborList::history, WallHistory::history) with
// its width ends NLST and WHST; a file of an earlier version has none (width 0).
constexpr uint32_t kVersion = 4;

// v[tpos[k]] -> out[k], when v holds one value per pair in the transposed order.
// One part (the force or the torque) of each partner share, in pair order.
std::vector<Vec3> to_pair_order(const std::vector<PartnerShare>& v, Vec3 PartnerShare::*part,
                                const std::vector<uint32_t>& tpos) {
  std::vector<Vec3> out(v.size());
  if (v.size() != tpos.size()) return out;
  for (size_t k = 0; k < v.size(); ++k) out[k] = v[tpos[k]].*part;
  return out;
}
// The inverse, with zero for pairs whose state is 0 (not interacting); all zero when the sizes
// do not match (an unprimed file holds no shares).
std::vector<PartnerShare> to_transposed_order(const std::vector<Vec3>& force,
                                              const std::vector<Vec3>& torque,
                                              const std::vector<uint32_t>& tpos,
                                              const std::vector<uint8_t>& state) {
  std::vector<PartnerShare> out(force.size());
  if (force.size() != tpos.size() || torque.size() != force.size() || state.size() != force.size())
    return out;
  for (size_t k = 0; k < force.size(); ++k)
    if (state[k]) out[tpos[k]] = {force[k], torque[k]};
  return out;
}
constexpr uint32_t kEndianMarker = 0x01020304;
const Vec3 kZeroSpring{};  // what a pair without contact state holds (core/neighbor_list.hpp)
constexpr size_t kHeaderBytes = 48;
constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ULL, kFnvPrime = 0x100000001b3ULL;

static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_trivially_copyable_v<Vec3>,
              "Vec3 is written as three packed doubles");

uint64_t fnv1a(uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t k = 0; k < n; ++k) h = (h ^ p[k]) * kFnvPrime;
  return h;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// Writing

class Writer {
 public:
  explicit Writer(std::FILE* f) : f_(f) {}
  void bytes(const void* p, size_t n) {
    if (n == 0) return;
    if (std::fwrite(p, 1, n, f_) != n) throw std::runtime_error(std::strerror(errno));
    hash_ = fnv1a(hash_, p, n);
    size_ += n;
  }
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  template <class T>
  void put_vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  void put_str(const std::string& s) {
    put<uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  void tag(const char* t) { bytes(t, 4); }
  uint64_t size() const { return size_; }
  uint64_t hash() const { return hash_; }

 private:
  std::FILE* f_;
  uint64_t hash_ = kFnvOffset, size_ = 0;
};

void write_header(unsigned char* h, uint64_t payload_bytes, uint64_t checksum) {
  const uint32_t u32[6] = {kVersion,
                           kEndianMarker,
                           uint32_t(sizeof(double)),
                           uint32_t(sizeof(Vec3)),
                           uint32_t(kWallSlots),
                           0};
  std::memcpy(h, kMagic, 8);
  std::memcpy(h + 8, u32, sizeof u32);
  std::memcpy(h + 32, &payload_bytes, 8);
  std::memcpy(h + 40, &checksum, 8);
}

void write_payload(Writer& w, const System& s, const CheckpointMeta& meta) {
  w.tag("META");
  w.put_str(meta.scene_text);
  w.put<uint64_t>(meta.frames_written);
  w.put<double>(meta.next_frame_time);
  w.put<double>(meta.next_checkpoint_time);

  w.tag("SCEN");
  w.put<int32_t>(s.contacts.n_types());
  w.put<int32_t>(s.contacts.n_wall_materials());
  w.put<uint64_t>(s.walls.planes.size());
  for (const PlaneWall& p : s.walls.planes) {
    w.put(p.point);
    w.put(p.normal);
    w.put<uint16_t>(p.material);
  }
  w.put<uint64_t>(s.walls.meshes.size());
  for (const MeshWall& m : s.walls.meshes) {
    w.put<uint64_t>(m.mesh ? m.mesh->triangle_count() : 0);
    w.put<double>(m.motion.tilt);
    w.put<double>(m.motion.omega);
    w.put<double>(m.motion.phase0);
    w.put(m.motion.origin);
    w.put<uint16_t>(m.material);
  }

  w.tag("SYST");
  w.put<double>(s.time);
  w.put<uint64_t>(s.step);
  w.put<double>(s.dt);
  w.put(s.gravity);
  w.put<int32_t>(s.reorder_every);
  w.put<uint8_t>(s.primed ? 1 : 0);
  const StageTimes& t = s.times;
  for (double v : {t.predict, t.neighbors, t.pair_forces, t.wall_forces, t.correct}) w.put(v);

  w.tag("PART");
  const ParticleStore& p = s.particles;
  w.put<uint64_t>(p.size());
  w.put_vec(p.x);
  w.put_vec(p.v);
  w.put_vec(p.w);
  w.put_vec(p.f);
  w.put_vec(p.t);
  w.put_vec(p.radius);
  w.put_vec(p.mass);
  w.put_vec(p.inv_mass);
  w.put_vec(p.inv_inertia);
  w.put_vec(p.liquid);
  w.put_vec(p.type);
  w.put_vec(p.id);

  w.tag("SCRA");
  // The half kicks live within a step (PartnerData); the file keeps their (empty) slots.
  w.put_vec(std::vector<Vec3>{});
  w.put_vec(std::vector<Vec3>{});
  // The stepper keeps the pair contributions in the transposed (partner) order; the file holds
  // them in pair order, as format version 1 always did.
  w.put_vec(to_pair_order(s.partner_share, &PartnerShare::force, s.pairs.tpos));
  w.put_vec(to_pair_order(s.partner_share, &PartnerShare::torque, s.pairs.tpos));

  w.tag("NLST");
  const NeighborList& nl = s.pairs;
  const NeighborList::Snapshot ns = nl.snapshot();
  w.put<double>(ns.skin);
  w.put<double>(ns.reach);
  w.put_vec(ns.type_reach);
  w.put<int32_t>(ns.n_types);
  w.put<uint64_t>(ns.builds);
  w.put_vec(ns.x_at_build);
  w.put_vec(ns.extra_skin);
  w.put_vec(nl.start);
  w.put_vec(nl.partner);
  w.put_vec(nl.spring);
  w.put_vec(nl.state);
  w.put_vec(nl.tstart);
  w.put_vec(nl.transposed_pairs());
  w.put<int32_t>(nl.history_width());
  w.put_vec(nl.history);

  w.tag("WHST");  // field by field: WallSlot has padding
  const std::vector<WallSlot>& slots = s.wall_history.slots;
  w.put<uint64_t>(slots.size());
  for (const WallSlot& sl : slots) {
    w.put(sl.normal.vec3());  // as Vec3: the format predates the single-precision normal
    w.put(sl.spring);
    w.put<uint16_t>(sl.wall);
    w.put<uint8_t>(sl.state);
  }
  w.put<int32_t>(s.wall_history.width);
  w.put_vec(s.wall_history.history);

  w.tag("WALL");
  const WallSet::Snapshot ws = s.walls.snapshot();
  w.put<double>(ws.skin);
  w.put<double>(ws.reach);
  w.put_vec(ws.type_reach);
  w.put<uint64_t>(ws.builds);
  w.put<double>(ws.t_build);
  w.put<double>(ws.rho_max);
  w.put_vec(ws.x_build);
  w.put_vec(ws.clearance);
  w.put_vec(ws.xq_body);
  w.put_vec(ws.near);
  w.put_vec(ws.near_slot);
  w.put_vec(ws.cand_start);
  w.put_vec(ws.cand);

  w.tag("END ");
}

// ---------------------------------------------------------------------------------------------
// Reading

class Reader {
 public:
  Reader(std::FILE* f, uint64_t payload_bytes, const std::string& path)
      : f_(f), left_(payload_bytes), path_(path) {}
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error("checkpoint '" + path_ + "': " + why);
  }
  void bytes(void* p, size_t n, const char* what) {
    if (n > left_) fail(std::string("corrupted: '") + what + "' runs past the end of the payload");
    if (n && std::fread(p, 1, n, f_) != n) fail(std::string("read error in '") + what + "'");
    left_ -= n;
  }
  template <class T>
  T get(const char* what) {
    T v;
    bytes(&v, sizeof v, what);
    return v;
  }
  template <class T>
  void get_vec(std::vector<T>& v, const char* what) {
    const uint64_t n = get<uint64_t>(what);
    if (n > left_ / sizeof(T))
      fail(std::string("corrupted: '") + what + "' runs past the end of the payload");
    v.resize(n);
    bytes(v.data(), n * sizeof(T), what);
  }
  std::string get_str(const char* what) {
    std::vector<char> c;
    get_vec(c, what);
    return std::string(c.begin(), c.end());
  }
  void expect_tag(const char* t) {
    char got[4];
    bytes(got, 4, t);
    if (std::memcmp(got, t, 4) != 0) fail(std::string("corrupted: section '") + t + "' expected");
  }
  uint64_t left() const { return left_; }

 private:
  std::FILE* f_;
  uint64_t left_;
  const std::string& path_;
};

// Everything a checkpoint holds, parsed but not yet applied.
struct Loaded {
  CheckpointMeta meta;
  int32_t n_types = 0, n_wall_materials = 0;
  std::vector<PlaneWall> planes;
  struct Mesh {
    uint64_t triangles = 0;
    PanMotion motion;
    uint16_t material = 0;
  };
  std::vector<Mesh> meshes;
  double time = 0, dt = 0;
  uint64_t step = 0;
  Vec3 gravity;
  int32_t reorder_every = 0;
  bool primed = false;
  StageTimes times;
  ParticleStore particles;
  std::vector<Vec3> kick_v, kick_w, pair_force_j, pair_torque_j;
  NeighborList::Snapshot nl;
  std::vector<uint32_t> start, partner, tstart, tpair;
  std::vector<Vec3> spring;
  std::vector<uint8_t> state;
  int32_t history_width = 0, wall_history_width = 0;  // the model's history per contact (Vec3)
  std::vector<Vec3> history, wall_history;
  std::vector<WallSlot> slots;
  WallSet::Snapshot walls;
};

void read_payload(Reader& r, Loaded& L, uint32_t version) {
  r.expect_tag("META");
  L.meta.scene_text = r.get_str("scene_text");
  L.meta.frames_written = r.get<uint64_t>("frames_written");
  L.meta.next_frame_time = r.get<double>("next_frame_time");
  L.meta.next_checkpoint_time = r.get<double>("next_checkpoint_time");

  r.expect_tag("SCEN");
  L.n_types = r.get<int32_t>("n_types");
  L.n_wall_materials = r.get<int32_t>("n_wall_materials");
  const uint64_t np = r.get<uint64_t>("plane count");
  if (np > r.left()) r.fail("corrupted: plane count");
  L.planes.resize(np);
  for (PlaneWall& p : L.planes) {
    p.point = r.get<Vec3>("plane point");
    p.normal = r.get<Vec3>("plane normal");
    p.material = r.get<uint16_t>("plane material");
  }
  const uint64_t nm = r.get<uint64_t>("mesh count");
  if (nm > r.left()) r.fail("corrupted: mesh count");
  L.meshes.resize(nm);
  for (Loaded::Mesh& m : L.meshes) {
    m.triangles = r.get<uint64_t>("mesh triangle count");
    m.motion.tilt = r.get<double>("mesh tilt");
    m.motion.omega = r.get<double>("mesh omega");
    m.motion.phase0 = r.get<double>("mesh phase0");
    m.motion.origin = r.get<Vec3>("mesh origin");
    m.material = r.get<uint16_t>("mesh material");
  }

  r.expect_tag("SYST");
  L.time = r.get<double>("time");
  L.step = r.get<uint64_t>("step");
  L.dt = r.get<double>("dt");
  L.gravity = r.get<Vec3>("gravity");
  L.reorder_every = r.get<int32_t>("reorder_every");
  L.primed = r.get<uint8_t>("primed") != 0;
  StageTimes& t = L.times;
  for (double* v : {&t.predict, &t.neighbors, &t.pair_forces, &t.wall_forces, &t.correct})
    *v = r.get<double>("stage times");

  r.expect_tag("PART");
  ParticleStore& p = L.particles;
  const uint64_t n = r.get<uint64_t>("particle count");
  r.get_vec(p.x, "x");
  r.get_vec(p.v, "v");
  r.get_vec(p.w, "w");
  r.get_vec(p.f, "f");
  r.get_vec(p.t, "t");
  r.get_vec(p.radius, "radius");
  r.get_vec(p.mass, "mass");
  r.get_vec(p.inv_mass, "inv_mass");
  r.get_vec(p.inv_inertia, "inv_inertia");
  r.get_vec(p.liquid, "liquid");
  r.get_vec(p.type, "type");
  r.get_vec(p.id, "id");
  const size_t sizes[] = {p.x.size(),           p.v.size(),      p.w.size(),    p.f.size(),
                          p.t.size(),           p.radius.size(), p.mass.size(), p.inv_mass.size(),
                          p.inv_inertia.size(), p.liquid.size(), p.type.size(), p.id.size()};
  for (size_t k : sizes)
    if (k != n) r.fail("corrupted: particle arrays differ in length");

  r.expect_tag("SCRA");
  r.get_vec(L.kick_v, "kick_v");
  r.get_vec(L.kick_w, "kick_w");
  r.get_vec(L.pair_force_j, "pair_force_j");
  r.get_vec(L.pair_torque_j, "pair_torque_j");

  r.expect_tag("NLST");
  L.nl.skin = r.get<double>("neighbor skin");
  L.nl.reach = r.get<double>("neighbor reach");
  r.get_vec(L.nl.type_reach, "neighbor type reach");
  L.nl.n_types = r.get<int32_t>("neighbor n_types");
  L.nl.builds = r.get<uint64_t>("neighbor builds");
  r.get_vec(L.nl.x_at_build, "neighbor x_at_build");
  if (version >= 3) r.get_vec(L.nl.extra_skin, "neighbor extra_skin");
  r.get_vec(L.start, "neighbor start");
  r.get_vec(L.partner, "neighbor partner");
  r.get_vec(L.spring, "neighbor spring");
  r.get_vec(L.state, "neighbor state");
  r.get_vec(L.tstart, "neighbor tstart");
  r.get_vec(L.tpair, "neighbor tpair");
  if (version >= 4) {
    L.history_width = r.get<int32_t>("neighbor history width");
    r.get_vec(L.history, "neighbor history");
  }

  r.expect_tag("WHST");
  const uint64_t ns = r.get<uint64_t>("wall history size");
  if (ns > r.left()) r.fail("corrupted: wall history size");
  L.slots.resize(ns);
  for (WallSlot& sl : L.slots) {
    sl.normal = UnitVec3f(r.get<Vec3>("wall slot normal"));
    sl.spring = r.get<Vec3>("wall slot spring");
    sl.wall = r.get<uint16_t>("wall slot wall");
    sl.state = r.get<uint8_t>("wall slot state");
  }
  if (version >= 4) {
    L.wall_history_width = r.get<int32_t>("wall history width");
    r.get_vec(L.wall_history, "wall model history");
  }

  r.expect_tag("WALL");
  WallSet::Snapshot& w = L.walls;
  w.skin = r.get<double>("wall skin");
  w.reach = r.get<double>("wall reach");
  r.get_vec(w.type_reach, "wall type reach");
  w.builds = r.get<uint64_t>("wall builds");
  w.t_build = r.get<double>("wall t_build");
  w.rho_max = r.get<double>("wall rho_max");
  r.get_vec(w.x_build, "wall x_build");
  r.get_vec(w.clearance, "wall clearance");
  r.get_vec(w.xq_body, "wall xq_body");
  r.get_vec(w.near, "wall near");
  r.get_vec(w.near_slot, "wall near_slot");
  r.get_vec(w.cand_start, "wall cand_start");
  r.get_vec(w.cand, "wall cand");

  r.expect_tag("END ");
  if (r.left() != 0) r.fail("corrupted: data after the end section");
}

// Checks that the checkpoint fits the scene already in `s`.
void check_scene(const Reader& r, const Loaded& L, const System& s) {
  const ContactTable& c = s.contacts;
  if (L.n_types != c.n_types() || L.n_wall_materials != c.n_wall_materials())
    r.fail("contact table size mismatch: checkpoint has " + std::to_string(L.n_types) +
           " particle types and " + std::to_string(L.n_wall_materials) +
           " wall materials, the scene " + std::to_string(c.n_types()) + " and " +
           std::to_string(c.n_wall_materials()));
  const WallSet& ws = s.walls;
  if (L.planes.size() != ws.planes.size() || L.meshes.size() != ws.meshes.size())
    r.fail("wall count mismatch: checkpoint has " + std::to_string(L.planes.size()) +
           " plane and " + std::to_string(L.meshes.size()) + " mesh walls, the scene " +
           std::to_string(ws.planes.size()) + " and " + std::to_string(ws.meshes.size()));
  auto vec = [](const Vec3& v) { return "(" + fmt(v.x) + ", " + fmt(v.y) + ", " + fmt(v.z) + ")"; };
  for (size_t k = 0; k < L.planes.size(); ++k) {
    const PlaneWall &a = L.planes[k], &b = ws.planes[k];
    const std::string who = "plane wall " + std::to_string(k) + " ";
    if (a.point != b.point)
      r.fail(who + "point differs: checkpoint " + vec(a.point) + ", scene " + vec(b.point));
    if (a.normal != b.normal)
      r.fail(who + "normal differs: checkpoint " + vec(a.normal) + ", scene " + vec(b.normal));
    if (a.material != b.material)
      r.fail(who + "material differs: checkpoint " + std::to_string(a.material) + ", scene " +
             std::to_string(b.material));
  }
  for (size_t k = 0; k < L.meshes.size(); ++k) {
    const Loaded::Mesh& a = L.meshes[k];
    const MeshWall& b = ws.meshes[k];
    const std::string who = "mesh wall " + std::to_string(k) + " ";
    if (!b.mesh) r.fail(who + "has no mesh in the scene");
    if (a.triangles != b.mesh->triangle_count())
      r.fail(who + "triangle count differs: checkpoint " + std::to_string(a.triangles) +
             ", scene " + std::to_string(b.mesh->triangle_count()));
    auto same = [&](const char* what, double x, double y) {
      if (x != y)
        r.fail(who + "motion " + what + " differs: checkpoint " + fmt(x) + ", scene " + fmt(y));
    };
    same("tilt", a.motion.tilt, b.motion.tilt);
    same("omega", a.motion.omega, b.motion.omega);
    same("phase0", a.motion.phase0, b.motion.phase0);
    if (a.motion.origin != b.motion.origin)
      r.fail(who + "motion origin differs: checkpoint " + vec(a.motion.origin) + ", scene " +
             vec(b.motion.origin));
    if (a.material != b.material)
      r.fail(who + "material differs: checkpoint " + std::to_string(a.material) + ", scene " +
             std::to_string(b.material));
  }
  // The search ranges come from the scene (skin, liquid bridge rupture gaps). They must be the
  // ones the saved lists were built with, or the scene's cohesion law and the lists disagree.
  // (A different skin is fine: the loaded System takes the scene's and rebuilds its lists.)
  const NeighborList::Snapshot np = s.pairs.snapshot();
  const WallSet::Snapshot wp = s.walls.snapshot();
  auto same_range = [&](const char* what, double a, double b) {
    if (a != b)
      r.fail(std::string(what) + " differs: checkpoint " + fmt(a) + ", scene " + fmt(b) +
             " (configure the scene's lists before loading)");
  };
  same_range("neighbor list reach", L.nl.reach, np.reach);
  same_range("wall reach", L.walls.reach, wp.reach);
  if (L.nl.type_reach != np.type_reach || L.nl.n_types != np.n_types)
    r.fail("neighbor list per-type reach table differs from the scene's");
  if (L.walls.type_reach != wp.type_reach)
    r.fail("wall per-type reach table differs from the scene's");
}

// Structural invariants the stepper relies on (indices in range), so that even a file written by
// a buggy build cannot make a resumed run read out of bounds.
void check_consistency(const Reader& r, const Loaded& L) {
  const size_t n = L.particles.size(), npairs = L.partner.size();
  auto bad = [&](const std::string& what) { r.fail("inconsistent state: " + what); };
  for (uint16_t t : L.particles.type)
    if (t >= L.n_types) bad("particle type out of range");
  if (L.nl.n_types && L.nl.type_reach.size() != size_t(L.nl.n_types) * size_t(L.nl.n_types))
    bad("neighbor list reach table has the wrong size");
  for (uint16_t t : L.particles.type)
    if ((L.nl.n_types && t >= L.nl.n_types) ||
        (!L.walls.type_reach.empty() && t >= L.walls.type_reach.size()))
      bad("particle type outside the reach tables");
  auto n_or_0 = [&](size_t size, size_t per, const char* what) {
    if (size != 0 && size != n * per) bad(std::string(what) + " has the wrong length");
  };
  n_or_0(L.kick_v.size(), 1, "kick_v");
  n_or_0(L.kick_w.size(), 1, "kick_w");
  n_or_0(L.nl.x_at_build.size(), 1, "neighbor x_at_build");
  n_or_0(L.nl.extra_skin.size(), 1, "neighbor extra_skin");
  for (float e : L.nl.extra_skin)
    if (!(e >= 0) || !std::isfinite(e)) bad("neighbor extra_skin is negative or not finite");
  auto csr = [&](const std::vector<uint32_t>& st, const std::vector<uint32_t>& idx, size_t bound,
                 const char* what) {
    if (st.empty() && idx.empty()) return;
    if (st.size() != n + 1 || st[0] != 0 || st[n] != idx.size())
      bad(std::string(what) + " offsets do not match");
    for (size_t i = 0; i < n; ++i)
      if (st[i] > st[i + 1]) bad(std::string(what) + " offsets decrease");
    for (uint32_t v : idx)
      if (v >= bound) bad(std::string(what) + " index out of range");
  };
  csr(L.start, L.partner, n, "neighbor list");
  csr(L.tstart, L.tpair, npairs, "neighbor transpose");
  if (L.start.empty() != L.tstart.empty() || L.tpair.size() != npairs ||
      L.spring.size() != npairs || L.state.size() != npairs)
    bad("neighbor list arrays differ in length");
  for (size_t k = 0; k < npairs; ++k)
    if (L.state[k] == 0 && std::memcmp(&L.spring[k], &kZeroSpring, sizeof(Vec3)) != 0)
      bad("neighbor history: pair " + std::to_string(k) + " holds a spring but no contact state");
  if (L.history_width < 0 || L.history_width > 4 || L.wall_history_width < 0 ||
      L.wall_history_width > 4)
    bad("contact model history width out of [0, 4]");
  const size_t hw = size_t(L.history_width), whw = size_t(L.wall_history_width);
  if (L.history.size() != npairs * hw) bad("neighbor model history does not match the list");
  for (size_t k = 0; k < npairs; ++k)
    for (size_t c = 0; c < hw && L.state[k] == 0; ++c)
      if (std::memcmp(&L.history[k * hw + c], &kZeroSpring, sizeof(Vec3)) != 0)
        bad("neighbor history: pair " + std::to_string(k) +
            " holds model history but no contact state");
  if (L.wall_history.size() != L.slots.size() * whw)
    bad("wall model history does not match the wall history");
  if (L.primed && (L.start.size() != n + 1 || L.pair_force_j.size() != npairs ||
                   L.pair_torque_j.size() != npairs || L.kick_v.size() != L.kick_w.size()))
    bad("primed, but the force scratch does not match the neighbor list");
  const size_t nwalls = L.planes.size() + L.meshes.size();
  for (const WallSlot& sl : L.slots)
    if (sl.state != 0 && sl.wall >= nwalls) bad("wall history names a missing wall");
  if (!L.planes.empty()) {  // one row per particle (core/wall_history.hpp)
    n_or_0(L.slots.size(), kWallSlots, "wall history");
    if (L.primed && L.slots.size() != n * kWallSlots)
      bad("primed, but the wall history does not match the particles");
  } else if (!L.meshes.empty()) {  // one row per mesh candidate
    const size_t rows = L.walls.near.size() * kWallSlots;
    if ((L.primed || !L.slots.empty()) && L.slots.size() != rows)
      bad("the wall history does not match the wall candidates");
  } else if (!L.slots.empty()) {
    bad("wall history without walls");
  }

  const WallSet::Snapshot& w = L.walls;
  const size_t nm = L.meshes.size();
  n_or_0(w.x_build.size(), 1, "wall x_build");
  n_or_0(w.near_slot.size(), 1, "wall near_slot");
  if (w.clearance.size() != w.xq_body.size()) bad("wall clearance and xq_body differ in length");
  n_or_0(w.clearance.size(), nm, "wall clearance");
  for (size_t k = 0; k < w.near.size(); ++k)
    if (w.near[k] >= n || (k > 0 && w.near[k] <= w.near[k - 1])) bad("wall near list");
  for (int64_t q : w.near_slot)
    if (q < -1 || q >= int64_t(w.near.size())) bad("wall near_slot out of range");
  if (w.near.empty() ? w.cand_start.size() > 1 : w.cand_start.size() != w.near.size() * nm + 1)
    bad("wall candidate offsets do not match");
  if (!w.cand_start.empty()) {
    if (w.cand_start[0] != 0 || w.cand_start.back() != w.cand.size())
      bad("wall candidate offsets do not match");
    for (size_t q = 0; q + 1 < w.cand_start.size(); ++q) {
      if (w.cand_start[q] > w.cand_start[q + 1]) bad("wall candidate offsets decrease");
      for (uint32_t c = w.cand_start[q]; c < w.cand_start[q + 1]; ++c)
        if (w.cand[c] >= L.meshes[q % nm].triangles) bad("wall candidate triangle out of range");
    }
  }
}

// Version 1 kept a wall history row per particle in every scene; without plane walls version 2
// keeps one per mesh candidate (row q = the row of particle near[q]).
void upgrade_from_v1(Loaded& L) {
  if (!L.planes.empty()) return;
  const size_t n = L.particles.size();
  if (L.meshes.empty() || L.slots.size() != n * kWallSlots) {
    if (L.meshes.empty()) L.slots.clear();
    return;  // anything else is left to check_consistency
  }
  std::vector<WallSlot> rows(L.walls.near.size() * kWallSlots);
  for (size_t q = 0; q < L.walls.near.size(); ++q) {
    const size_t i = L.walls.near[q];
    if (i >= n) return;  // reported by check_consistency
    std::copy_n(L.slots.data() + i * kWallSlots, kWallSlots, rows.data() + q * kWallSlots);
  }
  L.slots.swap(rows);
}

// First pass: the header and the payload checksum. Returns the payload size and sets *version.
uint64_t check_file(std::FILE* f, const std::string& path, uint32_t* version) {
  auto fail = [&](const std::string& why) -> void {
    throw std::runtime_error("checkpoint '" + path + "': " + why);
  };
  std::error_code ec;
  const uint64_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec) fail("cannot determine the file size: " + ec.message());
  unsigned char h[kHeaderBytes];
  const size_t got = std::fread(h, 1, kHeaderBytes, f);
  if (std::memcmp(h, kMagic, std::min<size_t>(got, 8)) != 0)
    fail("not a checkpoint (wrong magic, expected \"PELLETCK\")");
  if (got < kHeaderBytes)
    fail("truncated: " + std::to_string(file_bytes) + " bytes, shorter than the header");
  uint32_t u32[6];
  uint64_t payload_bytes, checksum;
  std::memcpy(u32, h + 8, sizeof u32);
  std::memcpy(&payload_bytes, h + 32, 8);
  std::memcpy(&checksum, h + 40, 8);
  if (u32[1] != kEndianMarker) {
    fail("byte order differs from this machine's (endianness marker 0x" + [&] {
      char b[16];
      std::snprintf(b, sizeof b, "%08x", u32[1]);
      return std::string(b);
    }() + ")");
  }
  if (u32[0] < 1 || u32[0] > kVersion)
    fail("unsupported format version " + std::to_string(u32[0]) +
         " (this build reads versions 1 to " + std::to_string(kVersion) + ")");
  if (version) *version = u32[0];
  if (u32[2] != sizeof(double) || u32[3] != sizeof(Vec3) || u32[4] != uint32_t(kWallSlots))
    fail("size mismatch: written with sizeof(double) = " + std::to_string(u32[2]) +
         ", sizeof(Vec3) = " + std::to_string(u32[3]) + ", kWallSlots = " + std::to_string(u32[4]) +
         "; this build has " + std::to_string(sizeof(double)) + ", " +
         std::to_string(sizeof(Vec3)) + ", " + std::to_string(kWallSlots));
  if (file_bytes - kHeaderBytes < payload_bytes)
    fail("truncated: " + std::to_string(file_bytes) + " bytes, the header announces " +
         std::to_string(kHeaderBytes + payload_bytes));
  if (file_bytes - kHeaderBytes > payload_bytes)
    fail(std::to_string(file_bytes - kHeaderBytes - payload_bytes) +
         " unexpected bytes after the payload");
  uint64_t hash = kFnvOffset, left = payload_bytes;
  std::vector<unsigned char> buf(size_t(1) << 20);
  while (left > 0) {
    const size_t want = size_t(std::min<uint64_t>(left, buf.size()));
    if (std::fread(buf.data(), 1, want, f) != want) fail("read error");
    hash = fnv1a(hash, buf.data(), want);
    left -= want;
  }
  if (hash != checksum) fail("checksum mismatch: the file is corrupted");
  return payload_bytes;
}

}  // namespace

void save_checkpoint(const std::string& path, const System& s, const CheckpointMeta& meta) {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    File f(std::fopen(tmp.c_str(), "wb"));
    if (!f) throw std::runtime_error(std::strerror(errno));
    unsigned char h[kHeaderBytes] = {};
    write_header(h, 0, 0);  // placeholder, patched below
    if (std::fwrite(h, 1, kHeaderBytes, f.get()) != kHeaderBytes)
      throw std::runtime_error(std::strerror(errno));
    Writer w(f.get());
    write_payload(w, s, meta);
    write_header(h, w.size(), w.hash());
    if (std::fseek(f.get(), 0, SEEK_SET) != 0 ||
        std::fwrite(h, 1, kHeaderBytes, f.get()) != kHeaderBytes)
      throw std::runtime_error(std::strerror(errno));
    if (std::fclose(f.release()) != 0) throw std::runtime_error(std::strerror(errno));
  });
}

namespace {
// Reads, verifies and upgrades the file at `path`; checks its fit to `scene` unless null.
Loaded read_checked(const std::string& path, const System* scene) {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f)
    throw std::runtime_error("checkpoint '" + path + "': cannot open: " + std::strerror(errno));
  uint32_t version = kVersion;
  const uint64_t payload_bytes = check_file(f.get(), path, &version);
  if (std::fseek(f.get(), long(kHeaderBytes), SEEK_SET) != 0)
    throw std::runtime_error("checkpoint '" + path + "': seek failed");
  Reader r(f.get(), payload_bytes, path);
  Loaded L;
  read_payload(r, L, version);
  if (version == 1) upgrade_from_v1(L);
  if (scene) check_scene(r, L, *scene);
  check_consistency(r, L);
  return L;
}
}  // namespace

CheckpointBed load_checkpoint_bed(const std::string& path) {
  Loaded L = read_checked(path, nullptr);
  CheckpointBed bed;
  bed.particles = std::move(L.particles);
  bed.time = L.time;
  for (const Loaded::Mesh& m : L.meshes) bed.meshes.push_back({m.motion, m.triangles});
  return bed;
}

std::string checkpoint_scene_text(const std::string& path) {
  return read_checked(path, nullptr).meta.scene_text;
}

uint64_t checkpoint_step(const std::string& path) { return read_checked(path, nullptr).step; }

void load_checkpoint(const std::string& path, System& s, CheckpointMeta& meta) {
  Loaded L = read_checked(path, &s);

  // Commit: nothing below throws.
  s.time = L.time;
  s.step = L.step;
  s.dt = L.dt;
  s.gravity = L.gravity;
  s.reorder_every = L.reorder_every;
  s.primed = L.primed;
  s.times = L.times;
  s.particles = std::move(L.particles);
  NeighborList& nl = s.pairs;
  const double pair_skin = nl.skin(), wall_skin = s.walls.skin();  // the scene's
  nl.restore(std::move(L.nl));
  nl.start = std::move(L.start);
  nl.partner = std::move(L.partner);
  nl.spring = std::move(L.spring);
  nl.state = std::move(L.state);
  nl.tstart = std::move(L.tstart);
  nl.set_transposed_pairs(L.tpair);
  // Back to the transposed order; a pair out of contact contributes zero (the force stage
  // writes a pair's slot only while it interacts).
  s.partner_share = to_transposed_order(L.pair_force_j, L.pair_torque_j, nl.tpos, nl.state);
  nl.set_history_width(L.history_width);
  nl.history = std::move(L.history);
  s.wall_history.slots = std::move(L.slots);
  s.wall_history.width = L.wall_history_width;
  s.wall_history.history = std::move(L.wall_history);
  s.walls.restore(std::move(L.walls));
  // The scene asks for another skin (e.g. run.skin = auto at another dt): take it; both lists
  // are rebuilt at the next step (the bookkeeping of their builds is dropped).
  if (nl.skin() != pair_skin) nl.set_skin(pair_skin);
  if (s.walls.skin() != wall_skin) s.walls.set_skin(wall_skin);
  meta = std::move(L.meta);
}

}  // namespace pellet::io
