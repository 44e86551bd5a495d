// Tangential history of particle-wall contacts: a few slots per particle, each remembering the
// wall, the last contact normal, the spring and the bridge state. A new contact takes over the
// slot of the same wall whose normal is closest (within 60 degrees), so the history follows a
// contact that slides from one triangle to its neighbour on a smooth surface, while the two
// faces of a concave corner keep separate springs.
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/vec3.hpp"

namespace pellet {

constexpr int kWallSlots = 4;

// A unit vector in single precision (6e-8 rad of rounding).
struct UnitVec3f {
  float x = 0, y = 0, z = 0;
  UnitVec3f() = default;
  explicit UnitVec3f(const Vec3& v) : x(float(v.x)), y(float(v.y)), z(float(v.z)) {}
  Vec3 vec3() const { return {x, y, z}; }
};

struct WallSlot {
  Vec3 spring;  // tangential spring xi (m)
  // Last contact normal (world). Single precision: it only picks the slot a contact continues
  // (its cosine against 0.5 and against the other slots'), it never enters a force; a slot
  // then takes 40 bytes instead of 56 (a mesh candidate holds kWallSlots of them).
  UnitVec3f normal;
  uint16_t wall = 0;
  uint8_t state = 0;  // PairStateBits; 0 = free slot
};
static_assert(sizeof(WallSlot) == 40, "WallSlot packs in 40 bytes");

// True when every field of the slot is as in WallSlot{} (bit for bit: a -0.0 is history).
inline bool is_empty_slot(const WallSlot& sl) {
  auto zero_bits = [](const void* v, size_t bytes) {
    const unsigned char* c = static_cast<const unsigned char*>(v);
    for (size_t k = 0; k < bytes; ++k)
      if (c[k]) return false;
    return true;
  };
  return sl.state == 0 && sl.wall == 0 && zero_bits(&sl.spring, sizeof sl.spring) &&
         zero_bits(&sl.normal, sizeof sl.normal);
}

// Rows of kWallSlots slots. A scene with plane walls keeps one row per particle (a plane can
// touch any particle); a scene of mesh walls only keeps one row per mesh candidate
// (WallSet::mesh_candidates()), so the few particles near the pan hold history and the wall
// stage reads it contiguously. wall_history_row() (system.hpp) gives a particle's row.
// The contact model's own history beyond the spring (NeighborList::history's counterpart) sits in
// `history`: `width` Vec3 per slot, row i's at [i kWallSlots width, (i + 1) kWallSlots width),
// zero while its slot is free. Empty for a width of 0, the default.
struct WallHistory {
  std::vector<WallSlot> slots;  // kWallSlots per row
  std::vector<Vec3> history;
  int width = 0;
  void resize(size_t rows) {
    slots.resize(rows * kWallSlots);
    history.resize(rows * kWallSlots * size_t(width));
  }
  WallSlot* of(size_t i) { return slots.data() + i * kWallSlots; }
  const WallSlot* of(size_t i) const { return slots.data() + i * kWallSlots; }
  // Slot k of row i's model history (width Vec3).
  Vec3* history_of(size_t i, int k) {
    return history.data() + (i * kWallSlots + size_t(k)) * size_t(width);
  }
};

// Slot of `hits` contact with (wall, normal) among the particle's slots, or a free one; -1 when
// all are taken. `used` marks slots already matched this step.
[[gnu::always_inline]] inline int match_wall_slot(const WallSlot* s, uint16_t wall,
                                                  const Vec3& normal, const bool* used) {
  int best = -1;
  double best_dot = 0.5;  // cos 60 deg
  for (int k = 0; k < kWallSlots; ++k) {
    if (used[k] || s[k].state == 0 || s[k].wall != wall) continue;
    const double d = dot(s[k].normal.vec3(), normal);
    if (d > best_dot) {
      best_dot = d;
      best = k;
    }
  }
  if (best >= 0) return best;
  for (int k = 0; k < kWallSlots; ++k)
    if (!used[k] && s[k].state == 0) return k;
  return -1;
}

}  // namespace pellet
