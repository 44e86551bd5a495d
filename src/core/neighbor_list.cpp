#include "core/neighbor_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pellet {
namespace {

constexpr int kMaxLevels = 16;
constexpr int64_t kCellBits = 21;
constexpr int64_t kCellMax = (int64_t(1) << kCellBits) - 1;

inline uint64_t pack_cell(int64_t ix, int64_t iy, int64_t iz) {
  return (uint64_t(ix) << (2 * kCellBits)) | (uint64_t(iy) << kCellBits) | uint64_t(iz);
}
inline uint64_t mix(uint64_t k) {  // splitmix64 finaliser
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  return k ^ (k >> 31);
}

// One level's cell grid: members sorted by cell key, and an open-addressing hash from key to
// the members' range. Memory O(members), whatever the extent of the domain.
struct LevelGrid {
  double rmax = 0, cell = 1;
  Vec3 origin;
  std::vector<uint64_t> keys;      // sorted
  std::vector<uint32_t> members;   // particle indices in key order
  std::vector<uint64_t> hash_key;  // ~0 = empty slot
  std::vector<uint32_t> hash_begin, hash_count;
  uint64_t mask = 0;

  int64_t coord(double v, double o) const {
    const double c = std::floor((v - o) / cell);
    return static_cast<int64_t>(std::clamp(c, 0.0, double(kCellMax)));
  }
  void build(const std::vector<Vec3>& x, const std::vector<uint32_t>& idx) {
    std::vector<std::pair<uint64_t, uint32_t>> kv(idx.size());
    for (size_t k = 0; k < idx.size(); ++k) {
      const Vec3& p = x[idx[k]];
      kv[k] = {pack_cell(coord(p.x, origin.x), coord(p.y, origin.y), coord(p.z, origin.z)), idx[k]};
    }
    std::sort(kv.begin(), kv.end());
    keys.resize(kv.size());
    members.resize(kv.size());
    for (size_t k = 0; k < kv.size(); ++k) {
      keys[k] = kv[k].first;
      members[k] = kv[k].second;
    }
    size_t cap = 16;
    while (cap < 2 * kv.size()) cap <<= 1;
    mask = cap - 1;
    hash_key.assign(cap, ~uint64_t(0));
    hash_begin.assign(cap, 0);
    hash_count.assign(cap, 0);
    for (size_t k = 0; k < keys.size();) {
      size_t e = k;
      while (e < keys.size() && keys[e] == keys[k]) ++e;
      uint64_t h = mix(keys[k]) & mask;
      while (hash_key[h] != ~uint64_t(0)) h = (h + 1) & mask;
      hash_key[h] = keys[k];
      hash_begin[h] = static_cast<uint32_t>(k);
      hash_count[h] = static_cast<uint32_t>(e - k);
      k = e;
    }
  }
  // Calls fn(j) for every member in the cells overlapping the box centre +- range.
  template <class Fn>
  void visit(const Vec3& c, double range, Fn&& fn) const {
    if (members.empty()) return;
    const int64_t x0 = coord(c.x - range, origin.x), x1 = coord(c.x + range, origin.x);
    const int64_t y0 = coord(c.y - range, origin.y), y1 = coord(c.y + range, origin.y);
    const int64_t z0 = coord(c.z - range, origin.z), z1 = coord(c.z + range, origin.z);
    for (int64_t ix = x0; ix <= x1; ++ix)
      for (int64_t iy = y0; iy <= y1; ++iy)
        for (int64_t iz = z0; iz <= z1; ++iz) {
          const uint64_t key = pack_cell(ix, iy, iz);
          uint64_t h = mix(key) & mask;
          while (hash_key[h] != ~uint64_t(0)) {
            if (hash_key[h] == key) {
              const uint32_t b = hash_begin[h], e = b + hash_count[h];
              for (uint32_t m = b; m < e; ++m) fn(members[m]);
              break;
            }
            h = (h + 1) & mask;
          }
        }
  }
};

// Index of `j` in the sorted range partner[b, e), or -1.
inline int64_t find_sorted(const std::vector<uint32_t>& partner, uint32_t b, uint32_t e,
                           uint32_t j) {
  auto first = partner.begin() + b, last = partner.begin() + e;
  auto it = std::lower_bound(first, last, j);
  return (it != last && *it == j) ? int64_t(it - partner.begin()) : -1;
}

}  // namespace

int64_t NeighborList::find(uint32_t i, uint32_t j) const {
  if (i + 1 < start.size()) {
    const int64_t k = find_sorted(partner, start[i], start[i + 1], j);
    if (k >= 0) return k;
  }
  if (j + 1 < start.size()) return find_sorted(partner, start[j], start[j + 1], i);
  return -1;
}

double NeighborList::max_displacement2(const std::vector<Vec3>& x) const {
  if (x_at_build_.size() != x.size()) return std::numeric_limits<double>::infinity();
  double m = 0;
  const int64_t n = static_cast<int64_t>(x.size());
#pragma omp parallel for schedule(static) reduction(max : m)
  for (int64_t i = 0; i < n; ++i) m = std::max(m, norm2(x[i] - x_at_build_[i]));
  return m;
}

bool NeighborList::needs_rebuild(const std::vector<Vec3>& x) const {
  return max_displacement2(x) > 0.25 * skin_ * skin_;
}

void NeighborList::build(const ParticleStore& p, const std::vector<uint32_t>& old_index) {
  const size_t n = p.size();
  const auto& x = p.x;
  const auto& r = p.radius;
  const bool had_list = !start.empty();
  old_start_.swap(start);
  old_partner_.swap(partner);
  old_spring_.swap(spring);
  old_state_.swap(state);

  // Levels by radius.
  double rmax = 0;
  Vec3 lo{INFINITY, INFINITY, INFINITY};
  for (size_t i = 0; i < n; ++i) {
    rmax = std::max(rmax, r[i]);
    lo = {std::min(lo.x, x[i].x), std::min(lo.y, x[i].y), std::min(lo.z, x[i].z)};
  }
  std::vector<uint8_t> level(n);
  std::vector<std::vector<uint32_t>> level_members(kMaxLevels);
  double threshold[kMaxLevels];
  for (int k = 0; k < kMaxLevels; ++k) threshold[k] = rmax * std::ldexp(1.0, -(k + 1));
  for (size_t i = 0; i < n; ++i) {
    int k = 0;
    while (k + 1 < kMaxLevels && r[i] <= threshold[k]) ++k;
    level[i] = static_cast<uint8_t>(k);
    level_members[k].push_back(static_cast<uint32_t>(i));
  }
  std::vector<LevelGrid> grids(kMaxLevels);
  std::vector<int> used_levels;
  std::vector<double> level_reach(kMaxLevels, 0.0);  // largest reach of a pair within a level
  // Largest reach between a particle type and the types found on each level: the search range
  // of a particle on level b, so a wet scene's far-reaching large pairs do not widen the
  // stencil of every small particle.
  const int nt = n_types_ ? n_types_ : 1;
  std::vector<std::vector<bool>> level_has_type(kMaxLevels, std::vector<bool>(nt, false));
  std::vector<double> type_level_reach(size_t(nt) * kMaxLevels, reach_);
  for (int k = 0; k < kMaxLevels; ++k) {
    if (level_members[k].empty()) continue;
    used_levels.push_back(k);
    LevelGrid& g = grids[k];
    std::vector<bool>& seen = level_has_type[k];
    for (uint32_t i : level_members[k]) {
      g.rmax = std::max(g.rmax, r[i]);
      if (n_types_) seen[p.type[i]] = true;
    }
    level_reach[k] = reach_;
    if (n_types_) {
      level_reach[k] = 0;
      for (int a = 0; a < n_types_; ++a) {
        double to_level = 0;
        for (int b = 0; b < n_types_; ++b)
          if (seen[b]) to_level = std::max(to_level, reach(a, b));
        type_level_reach[size_t(a) * kMaxLevels + k] = to_level;
        if (seen[a]) level_reach[k] = std::max(level_reach[k], to_level);
      }
    }
    // Pairs within the level fit a 27-cell stencil; larger particles scan with a wider range.
    g.cell = 2 * g.rmax + skin_ + level_reach[k];
    g.origin = lo - Vec3{g.cell, g.cell, g.cell};
    g.build(x, level_members[k]);
  }

  // Search: particle i on level a scans levels b >= a (same size or smaller).
  const int nthreads = omp_get_max_threads();
  std::vector<std::vector<uint32_t>> buf(nthreads);
  std::vector<uint32_t> owner_thread(n), owner_offset(n);
  count_.assign(n, 0);
  const int64_t nn = static_cast<int64_t>(n);
#pragma omp parallel
  {
    const int tid = omp_get_thread_num();
    std::vector<uint32_t>& out = buf[tid];
    out.clear();
#pragma omp for schedule(static)
    for (int64_t ii = 0; ii < nn; ++ii) {
      const uint32_t i = static_cast<uint32_t>(ii);
      const size_t first = out.size();
      const Vec3 xi = x[i];
      const double ri = r[i];
      const uint16_t ti = p.type[i];
      for (int b : used_levels) {
        if (b < level[i]) continue;
        const bool same = (b == level[i]);
        const double range = ri + grids[b].rmax + skin_ +
                             type_level_reach[size_t(n_types_ ? ti : 0) * kMaxLevels + b];
        grids[b].visit(xi, range, [&](uint32_t j) {
          if (same && j <= i) return;
          const double cut = ri + r[j] + skin_ + reach(ti, p.type[j]);
          if (norm2(xi - x[j]) < cut * cut) out.push_back(j);
        });
      }
      std::sort(out.begin() + first, out.end());
      owner_thread[i] = static_cast<uint32_t>(tid);
      owner_offset[i] = static_cast<uint32_t>(first);
      count_[i] = static_cast<uint32_t>(out.size() - first);
    }
  }
  start.assign(n + 1, 0);
  for (size_t i = 0; i < n; ++i) start[i + 1] = start[i] + count_[i];
  const size_t npairs = start[n];
  partner.resize(npairs);
  spring.assign(npairs, Vec3{});
  state.assign(npairs, 0);

  // Copy lists into place and carry history over from the previous list.
  const bool remap = !old_index.empty();
#pragma omp parallel for schedule(static)
  for (int64_t ii = 0; ii < nn; ++ii) {
    const uint32_t i = static_cast<uint32_t>(ii);
    const uint32_t* src = buf[owner_thread[i]].data() + owner_offset[i];
    if (had_list && !remap && i + 1 < old_start_.size()) {
      // Same indices as at the last build: a pair keeps its owner, and both lists of i are
      // sorted by partner, so one merge walk carries the history over.
      uint32_t o = old_start_[i];
      const uint32_t oe = old_start_[i + 1];
      for (uint32_t k = 0; k < count_[i]; ++k) {
        const uint32_t j = src[k];
        const uint32_t pk = start[i] + k;
        partner[pk] = j;
        while (o < oe && old_partner_[o] < j) ++o;
        if (o < oe && old_partner_[o] == j) {
          spring[pk] = old_spring_[o];
          state[pk] = old_state_[o];
        }
      }
      continue;
    }
    for (uint32_t k = 0; k < count_[i]; ++k) {
      const uint32_t j = src[k];
      const uint32_t pk = start[i] + k;
      partner[pk] = j;
      if (!had_list) continue;
      const uint32_t oi = remap ? old_index[i] : i, oj = remap ? old_index[j] : j;
      int64_t ok = -1;
      if (oi + 1 < old_start_.size())
        ok = find_sorted(old_partner_, old_start_[oi], old_start_[oi + 1], oj);
      if (ok < 0 && oj + 1 < old_start_.size())
        ok = find_sorted(old_partner_, old_start_[oj], old_start_[oj + 1], oi);
      if (ok >= 0) {
        spring[pk] = old_spring_[ok];
        state[pk] = old_state_[ok];
      }
    }
  }

  // Transpose (counting sort by partner; pair indices ascend within each particle).
  tstart.assign(n + 1, 0);
  for (size_t k = 0; k < npairs; ++k) ++tstart[partner[k] + 1];
  for (size_t i = 0; i < n; ++i) tstart[i + 1] += tstart[i];
  tpair.resize(npairs);
  std::vector<uint32_t> fill(tstart.begin(), tstart.end() - 1);
  for (size_t k = 0; k < npairs; ++k) tpair[fill[partner[k]]++] = static_cast<uint32_t>(k);

  x_at_build_ = x;
  ++builds_;
}

size_t NeighborList::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(start) + bytes(partner) + bytes(spring) + bytes(state) + bytes(tstart) +
         bytes(tpair) + bytes(x_at_build_) + bytes(old_start_) + bytes(old_partner_) +
         bytes(old_spring_) + bytes(old_state_) + bytes(count_);
}

}  // namespace pellet
