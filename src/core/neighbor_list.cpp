#include "core/neighbor_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace pellet {
namespace {

constexpr int kMaxLevels = 16;
constexpr int64_t kSearchChunk = 256;  // particles per scheduled chunk of the search
constexpr int64_t kCellBits = 21;
constexpr int64_t kCellMax = (int64_t(1) << kCellBits) - 1;

inline uint64_t pack_cell(int64_t ix, int64_t iy, int64_t iz) {
  return (uint64_t(ix) << (2 * kCellBits)) | (uint64_t(iy) << kCellBits) | uint64_t(iz);
}

// Bump allocator over the memory a build is lent (ListBuildScratch): a part that does not fit
// gets memory of its own, freed with the arena. Parts are 64-byte aligned.
class Arena {
 public:
  explicit Arena(ListBuildScratch lent) {
    char* b = static_cast<char*>(lent.data);
    const size_t skip = b ? (64 - reinterpret_cast<uintptr_t>(b) % 64) % 64 : 0;
    if (b && lent.bytes > skip) {
      at_ = b + skip;
      left_ = lent.bytes - skip;
    }
  }
  size_t left() const { return left_; }            // lent bytes not yet taken
  size_t own_bytes() const { return own_bytes_; }  // taken from memory of its own
  template <class T>
  T* take(size_t count) {
    // Whole 64-byte lines, so every part starts on a line.
    const size_t bytes = (std::max<size_t>(count, 1) * sizeof(T) + 63) / 64 * 64;
    if (bytes <= left_) {
      T* p = reinterpret_cast<T*>(at_);
      at_ += bytes;
      left_ -= bytes;
      return p;
    }
    own_bytes_ += bytes;
    own_.emplace_back(new char[bytes + 64]);
    char* q = own_.back().get();
    return reinterpret_cast<T*>(q + (64 - reinterpret_cast<uintptr_t>(q) % 64) % 64);
  }

 private:
  char* at_ = nullptr;
  size_t left_ = 0, own_bytes_ = 0;
  std::vector<std::unique_ptr<char[]>> own_;
};

// One level's cell grid, hashed: cell (ix, iy, iz) goes to bucket ((ix ny + iy) nz + iz) mod 2^k
// (ny, nz: the grid's extent, 2^k >= 2 members), a dense index folded onto few buckets, so a
// column of cells along z occupies consecutive buckets and neighbouring columns nearby ones:
// a 27-cell stencil reads 9 contiguous runs. Members are counting-sorted by bucket (ascending
// particle index within a bucket) and keep a copy of their position and radius, so a visit
// reads contiguous memory. Buckets shared by distant cells (the fold) are told apart by each
// member's cell key. No sort, no probing: O(members + buckets) to build, memory O(members)
// whatever the extent of the domain.
struct MemberPos {
  double x, y, z, r;  // r: the radius plus the particle's extra skin (NeighborList::build)
};
// A grid's arrays are taken by place() from the build's arena (the lent memory where it fits,
// ListBuildScratch), not allocated each.
struct LevelGrid {
  double rmax = 0, cell = 1, inv_cell = 1;
  double reach_rmax = 0;  // the largest radius plus extra skin of a member (m)
  Vec3 origin;
  uint64_t ny = 1, nz = 1, mask = 0;
  size_t m = 0;                      // members
  uint32_t* bucket_start = nullptr;  // mask + 2 entries
  uint32_t* members = nullptr;       // particle indices in bucket order
  uint64_t* member_key = nullptr;    // cell key of each member
  MemberPos* member_pos = nullptr;   // x, y, z, r of each member
  uint16_t* member_type = nullptr;
  uint32_t* bucket_of = nullptr;  // scratch of build(): the bucket of each member
  uint64_t* key_of = nullptr;     // scratch of build(): the cell key of each member

  static size_t buckets_for(size_t members) {
    size_t cap = 16;
    while (cap < 2 * members) cap <<= 1;
    return cap;
  }
  // Takes the arrays of a grid of `members` members from the arena.
  void place(Arena& arena, size_t members) {
    m = members;
    member_pos = arena.take<MemberPos>(m);
    member_key = arena.take<uint64_t>(m);
    key_of = arena.take<uint64_t>(m);
    bucket_start = arena.take<uint32_t>(buckets_for(m) + 1);
    this->members = arena.take<uint32_t>(m);
    bucket_of = arena.take<uint32_t>(m);
    member_type = arena.take<uint16_t>(m);
  }

  int64_t coord(double v, double o) const {
    const double c = std::floor((v - o) * inv_cell);
    return static_cast<int64_t>(std::clamp(c, 0.0, double(kCellMax)));
  }
  uint64_t bucket(uint64_t ix, uint64_t iy, uint64_t iz) const {
    return ((ix * ny + iy) * nz + iz) & mask;
  }
  // idx: the level's m particles (place()), ascending; hi: upper corner of all particles (m);
  // extra: each particle's extra skin (m), or null for none.
  void build(const ParticleStore& p, const uint32_t* idx, const Vec3& hi, const float* extra) {
    const size_t cap = buckets_for(m);
    mask = cap - 1;
    ny = uint64_t(coord(hi.y, origin.y)) + 2;
    nz = uint64_t(coord(hi.z, origin.z)) + 2;
    std::fill_n(bucket_start, cap + 1, 0u);
    for (size_t k = 0; k < m; ++k) {
      const Vec3& xk = p.x[idx[k]];
      const int64_t ix = coord(xk.x, origin.x), iy = coord(xk.y, origin.y),
                    iz = coord(xk.z, origin.z);
      key_of[k] = pack_cell(ix, iy, iz);
      bucket_of[k] = static_cast<uint32_t>(bucket(ix, iy, iz));
      ++bucket_start[bucket_of[k] + 1];
    }
    for (size_t b = 0; b < cap; ++b) bucket_start[b + 1] += bucket_start[b];
    // bucket_start[b] is bucket b's fill cursor, then shifted back by one bucket.
    for (size_t k = 0; k < m; ++k) {
      const uint32_t at = bucket_start[bucket_of[k]]++;
      const uint32_t i = idx[k];
      const Vec3& xi = p.x[i];
      members[at] = i;
      member_key[at] = key_of[k];
      member_pos[at] = {xi.x, xi.y, xi.z, p.radius[i] + (extra ? double(extra[i]) : 0.0)};
      member_type[at] = p.type[i];
    }
    for (size_t b = cap - 1; b > 0; --b) bucket_start[b] = bucket_start[b - 1];
    bucket_start[0] = 0;
  }
  // Calls fn(begin, end, key0, nzr) for the member slots [begin, end) of the cells z0..z1 of
  // column (ix, iy), one run or two where it wraps around the buckets; a member of such a run
  // is in one of those cells iff member_key - key0 <= nzr (unsigned).
  template <class Fn>
  void visit_column(int64_t ix, int64_t iy, int64_t z0, int64_t z1, Fn&& fn) const {
    const uint64_t cap = mask + 1, nzr = uint64_t(z1 - z0);
    const uint64_t key0 = pack_cell(ix, iy, z0);
    const uint64_t b0 = bucket(ix, iy, z0), b1 = b0 + nzr + 1;
    if (nzr + 1 >= cap) {
      fn(bucket_start[0], bucket_start[cap], key0, nzr);
    } else if (b1 <= cap) {
      fn(bucket_start[b0], bucket_start[b1], key0, nzr);
    } else {  // the run wraps around the end of the buckets
      fn(bucket_start[b0], bucket_start[cap], key0, nzr);
      fn(bucket_start[0], bucket_start[b1 - cap], key0, nzr);
    }
  }
  // The runs of the cells overlapping the box centre +- range, one z column at a time.
  template <class Fn>
  void visit_runs(const Vec3& c, double range, Fn&& fn) const {
    if (m == 0) return;
    const int64_t x0 = coord(c.x - range, origin.x), x1 = coord(c.x + range, origin.x);
    const int64_t y0 = coord(c.y - range, origin.y), y1 = coord(c.y + range, origin.y);
    const int64_t z0 = coord(c.z - range, origin.z), z1 = coord(c.z + range, origin.z);
    for (int64_t ix = x0; ix <= x1; ++ix)
      for (int64_t iy = y0; iy <= y1; ++iy) visit_column(ix, iy, z0, z1, fn);
  }
  // Half of that stencil for a particle in cell (cx, cy, cz): the columns after its own in
  // (x, y) order, and its own column from its own cell up. A pair of particles of one level in
  // different cells is then found from the one in the smaller cell (in (x, y, z) order) only,
  // so the same-level search reads half the candidates; within one cell the smaller index owns
  // it.
  template <class Fn>
  void visit_runs_forward(const Vec3& c, double range, int64_t cx, int64_t cy, int64_t cz,
                          Fn&& fn) const {
    if (m == 0) return;
    const int64_t x1 = coord(c.x + range, origin.x);
    const int64_t y0 = coord(c.y - range, origin.y), y1 = coord(c.y + range, origin.y);
    const int64_t z0 = coord(c.z - range, origin.z), z1 = coord(c.z + range, origin.z);
    for (int64_t ix = cx; ix <= x1; ++ix)
      for (int64_t iy = (ix == cx ? cy : y0); iy <= y1; ++iy)
        visit_column(ix, iy, (ix == cx && iy == cy) ? cz : z0, z1, fn);
  }
};

// Index of `j` in the sorted range partner[b, e), or -1.
inline int64_t find_sorted(const uint32_t* partner, uint32_t b, uint32_t e, uint32_t j) {
  const uint32_t* it = std::lower_bound(partner + b, partner + e, j);
  return (it != partner + e && *it == j) ? int64_t(it - partner) : -1;
}

}  // namespace

std::vector<float> speed_extra_skin(const std::vector<float>& speed, double skin, double quantile,
                                    double max_extra) {
  std::vector<float> extra;
  if (speed.empty() || !(quantile > 0) || !(max_extra > 0)) return extra;
  std::vector<float> sorted = speed;
  const size_t q = std::min(sorted.size() - 1,
                            size_t(std::clamp(quantile, 0.0, 1.0) * double(sorted.size() - 1)));
  std::nth_element(sorted.begin(), sorted.begin() + q, sorted.end());
  const double v_q = sorted[q];
  extra.assign(speed.size(), 0.0f);
  for (size_t i = 0; i < speed.size(); ++i)
    if (speed[i] > v_q)  // v_q = 0: every moving particle gets max_extra
      extra[i] = float(std::min(max_extra, 0.5 * skin * (speed[i] / v_q - 1.0)));
  return extra;
}

int64_t NeighborList::find(uint32_t i, uint32_t j) const {
  if (i + 1 < start.size()) {
    const int64_t k = find_sorted(partner.data(), start[i], start[i + 1], j);
    if (k >= 0) return k;
  }
  if (j + 1 < start.size()) return find_sorted(partner.data(), start[j], start[j + 1], i);
  return -1;
}

void NeighborList::set_history_width(int width) {
  if (width < 0 || width > 4)
    throw std::invalid_argument("NeighborList: history width " + std::to_string(width) +
                                " out of [0, 4]");
  history_width_ = width;
  if (width == 0) std::vector<Vec3>().swap(history);
}

namespace {
// The previous list's pairs that carry history (a state bit; a pair without one holds a zero
// spring, see NeighborList::spring), in CSR by owner like the list, partners ascending: the
// build looks them up, and a pair it does not find starts with no history, which is what a
// pair without history holds anyway. About a fifth of the listed pairs touch, so this is a
// fifth of a copy of the history arrays (29 B per listed pair), and finding them reads only
// the state bytes.
struct KeptHistory {
  size_t n = 0;  // particles of the previous list (0: none)
  const uint32_t *start = nullptr, *partner = nullptr;
  const Vec3* spring = nullptr;
  const uint8_t* state = nullptr;
  const Vec3* history = nullptr;  // NeighborList::history, `width` per kept pair
  int width = 0;
};

KeptHistory keep_history(const std::vector<uint32_t>& start, const std::vector<uint32_t>& partner,
                         const std::vector<Vec3>& spring, const std::vector<uint8_t>& state,
                         const std::vector<Vec3>& history, int width, Arena& arena) {
  KeptHistory h;
  if (start.empty()) return h;
  // A width changed since the last build keeps no model history (it starts from zero).
  const bool with_history = width > 0 && history.size() == partner.size() * size_t(width);
  h.n = start.size() - 1;
  const int64_t nn = static_cast<int64_t>(h.n);
  uint32_t* kept_start = arena.take<uint32_t>(h.n + 1);
  kept_start[0] = 0;
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < nn; ++i) {
    uint32_t kept = 0;
    for (uint32_t k = start[i]; k < start[i + 1]; ++k) kept += state[k] != 0;
    kept_start[i + 1] = kept;
  }
  for (size_t i = 0; i < h.n; ++i) kept_start[i + 1] += kept_start[i];
  const size_t kept = kept_start[h.n];
  uint32_t* kept_partner = arena.take<uint32_t>(kept);
  Vec3* kept_spring = arena.take<Vec3>(kept);
  uint8_t* kept_state = arena.take<uint8_t>(kept);
  Vec3* kept_history = with_history ? arena.take<Vec3>(kept * size_t(width)) : nullptr;
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < nn; ++i) {
    uint32_t o = kept_start[i];
    for (uint32_t k = start[i]; k < start[i + 1]; ++k) {
      if (state[k] == 0) continue;
      kept_partner[o] = partner[k];
      kept_spring[o] = spring[k];
      kept_state[o] = state[k];
      if (kept_history)
        std::copy_n(history.data() + size_t(k) * width, width, kept_history + size_t(o) * width);
      ++o;
    }
  }
  h.start = kept_start, h.partner = kept_partner, h.spring = kept_spring, h.state = kept_state;
  h.history = kept_history;
  h.width = kept_history ? width : 0;
  return h;
}
}  // namespace

namespace {
// The particles of one build sorted into size levels, each level's cell grid, and how far a
// particle of each type reaches into each level.
struct Levels {
  size_t count[kMaxLevels] = {}, first[kMaxLevels + 1] = {};
  uint32_t* by_level = nullptr;  // the particles of each level, ascending, level after level
  std::vector<LevelGrid> grids = std::vector<LevelGrid>(kMaxLevels);
  std::vector<int> used;  // the levels that hold particles, ascending
  // Largest reach between a particle type and the types found on each level
  // ([type * kMaxLevels + level]): the search range of a particle on that level, so a wet
  // scene's far-reaching large pairs do not widen the stencil of every small particle.
  std::vector<double> type_level_reach;
  Vec3 lo, hi;  // corners of the box around every particle (m)
};

// Where the search put each particle's partners: its thread's buffer (the lent memory, or past
// it a vector of the thread's own), at its chunk's offset (NeighborList::chunk_thread_,
// chunk_offset_).
struct SearchOutput {
  std::vector<uint32_t*> out_of_thread;
  std::vector<std::vector<uint32_t>> spill;
  uint32_t* tcount = nullptr;  // per thread, one count per particle: the transpose's scratch
  size_t spill_bytes() const {
    size_t b = 0;
    for (const auto& v : spill) b += v.capacity() * sizeof(uint32_t);
    return b;
  }
};
}  // namespace

// One build's steps, in the order build() runs them; the scratch comes from `arena`.
struct NeighborList::Build {
  NeighborList& nl;
  const ParticleStore& p;
  const float* extra;  // each particle's extra skin (m), or null for none
  Arena arena;

  size_t n() const { return p.size(); }
  Levels sort_into_levels();
  void place_grids(Levels& lv);
  SearchOutput search(const Levels& lv);
  void size_lists();
  void copy_lists(const SearchOutput& out, const KeptHistory& old,
                  const std::vector<uint32_t>& old_index, bool had_list);
  void transpose(uint32_t* tcount);
};

// Levels by radius: level k holds radii in (r_max 2^-(k+1), r_max 2^-k] (NeighborList::level_).
Levels NeighborList::Build::sort_into_levels() {
  const auto& x = p.x;
  const auto& r = p.radius;
  const int64_t nn = static_cast<int64_t>(n());
  Levels lv;
  double rmax = 0;
  double lox = INFINITY, loy = INFINITY, loz = INFINITY;
  double hix = -INFINITY, hiy = -INFINITY, hiz = -INFINITY;
#pragma omp parallel for schedule(static) reduction(max                    \
                                                    : rmax, hix, hiy, hiz) \
    reduction(min                                                          \
              : lox, loy, loz)
  for (int64_t i = 0; i < nn; ++i) {
    rmax = std::max(rmax, r[i]);
    lox = std::min(lox, x[i].x);
    loy = std::min(loy, x[i].y);
    loz = std::min(loz, x[i].z);
    hix = std::max(hix, x[i].x);
    hiy = std::max(hiy, x[i].y);
    hiz = std::max(hiz, x[i].z);
  }
  lv.lo = {lox, loy, loz}, lv.hi = {hix, hiy, hiz};
  std::vector<uint8_t>& level = nl.level_;
  level.resize(n());
  double threshold[kMaxLevels];
  for (int k = 0; k < kMaxLevels; ++k) threshold[k] = rmax * std::ldexp(1.0, -(k + 1));
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < nn; ++i) {
    int k = 0;
    while (k + 1 < kMaxLevels && r[i] <= threshold[k]) ++k;
    level[i] = static_cast<uint8_t>(k);
  }
  for (size_t i = 0; i < n(); ++i) ++lv.count[level[i]];
  for (int k = 0; k < kMaxLevels; ++k) lv.first[k + 1] = lv.first[k] + lv.count[k];
  lv.by_level = arena.take<uint32_t>(n());
  size_t fill[kMaxLevels];
  std::copy_n(lv.first, kMaxLevels, fill);
  for (size_t i = 0; i < n(); ++i) lv.by_level[fill[level[i]]++] = static_cast<uint32_t>(i);
  return lv;
}

// Each used level's cell size (its pairs fit a 27-cell stencil; larger particles scan with a
// wider range) and reach per type, then its grid.
void NeighborList::Build::place_grids(Levels& lv) {
  const auto& r = p.radius;
  const int n_types = nl.n_types_;
  const int nt = n_types ? n_types : 1;
  lv.type_level_reach.assign(size_t(nt) * kMaxLevels, nl.reach_);
  for (int k = 0; k < kMaxLevels; ++k) {
    if (lv.count[k] == 0) continue;
    lv.used.push_back(k);
    LevelGrid& g = lv.grids[k];
    g.place(arena, lv.count[k]);
    std::vector<bool> seen(nt, false);  // the types found on this level
    for (size_t q = lv.first[k]; q < lv.first[k + 1]; ++q) {
      const uint32_t i = lv.by_level[q];
      g.rmax = std::max(g.rmax, r[i]);
      g.reach_rmax = std::max(g.reach_rmax, r[i] + (extra ? double(extra[i]) : 0.0));
      if (n_types) seen[p.type[i]] = true;
    }
    double level_reach = nl.reach_;  // the largest reach of a pair within the level
    if (n_types) {
      level_reach = 0;
      for (int a = 0; a < n_types; ++a) {
        double to_level = 0;
        for (int b = 0; b < n_types; ++b)
          if (seen[b]) to_level = std::max(to_level, nl.reach(a, b));
        lv.type_level_reach[size_t(a) * kMaxLevels + k] = to_level;
        if (seen[a]) level_reach = std::max(level_reach, to_level);
      }
    }
    g.cell = 2 * g.rmax + nl.skin_ + level_reach;
    g.inv_cell = 1.0 / g.cell;
    g.origin = lv.lo - Vec3{g.cell, g.cell, g.cell};
  }
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t u = 0; u < lv.used.size(); ++u)
    lv.grids[lv.used[u]].build(p, lv.by_level + lv.first[lv.used[u]], lv.hi, extra);
}

// The search: particle i on level a scans levels b >= a (same size or smaller) and lists the
// partners it owns, sorted; start[i + 1] holds i's count until size_lists.
SearchOutput NeighborList::Build::search(const Levels& lv) {
  const auto& x = p.x;
  const auto& r = p.radius;
  const std::vector<uint8_t>& level = nl.level_;
  const int64_t nn = static_cast<int64_t>(n());
  const double skin = nl.skin_, reach_all = nl.reach_;
  const int nthreads = omp_get_max_threads();
  SearchOutput so;
  so.tcount = arena.take<uint32_t>(size_t(nthreads) * n());  // for the transpose
  // Each thread's search output: its share of the lent memory left, or (past it) a vector.
  const size_t region =
      arena.left() / size_t(nthreads) / 64 * 64 / sizeof(uint32_t);  // whole lines
  so.out_of_thread.resize(static_cast<size_t>(nthreads));
  so.spill.resize(static_cast<size_t>(nthreads));
  for (int t = 0; t < nthreads; ++t)
    so.out_of_thread[t] = region >= 4096 ? arena.take<uint32_t>(region) : nullptr;
  // Particles go to the threads in chunks of kSearchChunk; a chunk's lists lie one after the
  // other in its thread's buffer from chunk_offset_, and start[i + 1] holds i's count until the
  // prefix sum (size_lists).
  const int64_t nchunks = (nn + kSearchChunk - 1) / kSearchChunk;
  nl.chunk_thread_.resize(size_t(nchunks));
  nl.chunk_offset_.resize(size_t(nchunks));
  nl.start.resize(n() + 1);
  uint32_t* const chunk_thread = nl.chunk_thread_.data();
  uint32_t* const chunk_offset = nl.chunk_offset_.data();
  uint32_t* const start = nl.start.data();
  const bool typed = nl.n_types_ != 0;
  const NeighborList& list = nl;
#pragma omp parallel
  {
    const int tid = omp_get_thread_num();
    // `out` holds `capacity` entries, `used` of them filled; past the lent region the output
    // moves to a vector grown by 1/8 (kept at its full size: resizing per cell run zero-fills
    // and was 11 % of a step at dt = 1e-5).
    uint32_t* out = so.out_of_thread[tid];
    size_t capacity = out ? region : 0, used = 0;
    std::vector<uint32_t>& spill_out = so.spill[tid];
    auto make_room = [&](size_t need) {
      if (need <= capacity) return;
      const bool leaving_lent = out != spill_out.data();
      spill_out.reserve(std::max<size_t>(4096, need + need / 8));
      if (leaving_lent) spill_out.assign(out, out + used);
      spill_out.resize(spill_out.capacity());
      out = spill_out.data();
      capacity = spill_out.size();
    };
#pragma omp for schedule(dynamic, 1)
    for (int64_t c = 0; c < nchunks; ++c) {
      chunk_thread[c] = static_cast<uint32_t>(tid);
      chunk_offset[c] = static_cast<uint32_t>(used);
      for (int64_t ii = c * kSearchChunk, ie = std::min(nn, ii + kSearchChunk); ii < ie; ++ii) {
        const uint32_t i = static_cast<uint32_t>(ii);
        const size_t first = used;
        const Vec3 xi = x[i];
        const double ri = r[i];
        const double ei = extra ? double(extra[i]) : 0.0;  // i's extra skin
        const uint16_t ti = p.type[i];
        const int li = level[i];
        for (int b : lv.used) {
          if (b < li) continue;
          const LevelGrid& g = lv.grids[b];
          const bool same = (b == li);
          // Pair cut: r_i + e_i + skin + (r_j + e_j, the member's r) + reach.
          const double range = (ri + ei) + g.reach_rmax + skin +
                               lv.type_level_reach[size_t(typed ? ti : 0) * kMaxLevels + b];
          const double cut0 = (ri + ei) + skin + (typed ? 0.0 : reach_all);
          const uint32_t* mem = g.members;
          const uint64_t* mkey = g.member_key;
          const MemberPos* mpos = g.member_pos;
          const uint16_t* mtype = g.member_type;
          // Same level: the forward half stencil; in i's own cell only higher indices.
          int64_t cx = 0, cy = 0, cz = 0;
          uint64_t own = ~uint64_t(0);
          if (same) {
            cx = g.coord(xi.x, g.origin.x), cy = g.coord(xi.y, g.origin.y);
            cz = g.coord(xi.z, g.origin.z);
            own = pack_cell(cx, cy, cz);
          }
          auto scan = [&](uint32_t sb, uint32_t se, uint64_t key0, uint64_t nzr) {
            size_t at = used;
            make_room(at + (se - sb));
            uint32_t* dst = out;
            for (uint32_t s = sb; s < se; ++s) {
              const MemberPos q = mpos[s];
              const double cut = cut0 + q.r + (typed ? list.reach(ti, mtype[s]) : 0.0);
              const double dx = xi.x - q.x, dy = xi.y - q.y, dz = xi.z - q.z;
              const uint32_t j = mem[s];
              const bool hit = (mkey[s] - key0 <= nzr) & (dx * dx + dy * dy + dz * dz < cut * cut) &
                               ((mkey[s] != own) | (j > i));
              dst[at] = j;
              at += hit;
            }
            used = at;
          };
          if (same)
            g.visit_runs_forward(xi, range, cx, cy, cz, scan);
          else
            g.visit_runs(xi, range, scan);
        }
        // Short lists: insertion sort by partner index.
        uint32_t* sorted = out + first;
        const int len = static_cast<int>(used - first);
        for (int a = 1; a < len; ++a) {
          const uint32_t v = sorted[a];
          int k = a;
          for (; k > 0 && sorted[k - 1] > v; --k) sorted[k] = sorted[k - 1];
          sorted[k] = v;
        }
        start[i + 1] = static_cast<uint32_t>(used - first);
      }
    }
    so.out_of_thread[tid] = out;
  }
  return so;
}

// The counts summed into offsets, and the per-pair arrays sized for them.
void NeighborList::Build::size_lists() {
  std::vector<uint32_t>& start = nl.start;
  start[0] = 0;
  for (size_t i = 0; i < n(); ++i) start[i + 1] += start[i];
  const size_t npairs = start[n()];
  resize_for_overwrite(nl.partner, npairs);
  resize_for_overwrite(nl.spring, npairs);
  resize_for_overwrite(nl.state, npairs);
  resize_for_overwrite(nl.history, npairs * size_t(nl.history_width_));
}

// The lists copied into place, each pair with the history it had in the previous list, or none;
// with a model history (NeighborList::history) that too, in a separate instantiation so that a
// list without it runs the plain loop. old_index: each particle's index at the previous build
// (empty: the same).
void NeighborList::Build::copy_lists(const SearchOutput& so, const KeptHistory& old,
                                     const std::vector<uint32_t>& old_index, bool had_list) {
  const int64_t nn = static_cast<int64_t>(n());
  const std::vector<uint32_t>& start = nl.start;
  std::vector<uint32_t>& partner = nl.partner;
  std::vector<Vec3>& spring = nl.spring;
  std::vector<uint8_t>& state = nl.state;
  const size_t hw = size_t(nl.history_width_);
  std::vector<Vec3>& history = nl.history;
  const std::vector<uint32_t>& chunk_thread = nl.chunk_thread_;
  const std::vector<uint32_t>& chunk_offset = nl.chunk_offset_;
  // Pair pk takes the model history of the old list's pair ok, or none (ok < 0).
  auto carry_history = [&](uint32_t pk, int64_t ok) {
    Vec3* to = history.data() + size_t(pk) * hw;
    if (ok >= 0 && old.history)
      std::copy_n(old.history + size_t(ok) * hw, hw, to);
    else
      std::fill_n(to, hw, Vec3{});
  };
  const bool remap = !old_index.empty();
  auto copy = [&](auto with_history) {
    constexpr bool kHistory = decltype(with_history)::value;
#pragma omp parallel for schedule(static)
    for (int64_t ii = 0; ii < nn; ++ii) {
      const uint32_t i = static_cast<uint32_t>(ii);
      const int64_t c = ii / kSearchChunk;
      const uint32_t base = start[i], count = start[i + 1] - base;
      const uint32_t* src =
          so.out_of_thread[chunk_thread[c]] + chunk_offset[c] + (base - start[c * kSearchChunk]);
      if (had_list && !remap && i < old.n) {
        // Same indices as at the last build: both lists of i are sorted by partner, so one merge
        // walk carries the history over; a pair whose owner changed (one of its particles
        // moved to another cell) is looked up in the other particle's old list.
        uint32_t o = old.start[i];
        const uint32_t oe = old.start[i + 1];
        for (uint32_t k = 0; k < count; ++k) {
          const uint32_t j = src[k];
          const uint32_t pk = base + k;
          partner[pk] = j;
          while (o < oe && old.partner[o] < j) ++o;
          int64_t ok = (o < oe && old.partner[o] == j) ? int64_t(o) : -1;
          if (ok < 0 && j < old.n) ok = find_sorted(old.partner, old.start[j], old.start[j + 1], i);
          if (ok >= 0) {
            spring[pk] = old.spring[ok];
            state[pk] = old.state[ok];
          } else {
            spring[pk] = Vec3{};
            state[pk] = 0;
          }
          if constexpr (kHistory) carry_history(pk, ok);
        }
        continue;
      }
      for (uint32_t k = 0; k < count; ++k) {
        const uint32_t j = src[k];
        const uint32_t pk = base + k;
        partner[pk] = j;
        spring[pk] = Vec3{};
        state[pk] = 0;
        if (!had_list) {
          if constexpr (kHistory) carry_history(pk, -1);
          continue;
        }
        const uint32_t oi = remap ? old_index[i] : i, oj = remap ? old_index[j] : j;
        int64_t ok = -1;
        if (oi < old.n) ok = find_sorted(old.partner, old.start[oi], old.start[oi + 1], oj);
        if (ok < 0 && oj < old.n)
          ok = find_sorted(old.partner, old.start[oj], old.start[oj + 1], oi);
        if (ok >= 0) {
          spring[pk] = old.spring[ok];
          state[pk] = old.state[ok];
        }
        if constexpr (kHistory) carry_history(pk, ok);
      }
    }
  };
  if (hw)
    copy(std::true_type{});
  else
    copy(std::false_type{});
}

// The transpose (tstart, tpos): a counting sort by partner, pair indices ascending within each
// particle. Each thread counts and scatters one block of pairs; blocks are in pair order, so the
// result does not depend on the thread count. tcount: one count per particle and thread.
void NeighborList::Build::transpose(uint32_t* tcount) {
  const size_t npairs = nl.partner.size();
  const uint32_t* const partner = nl.partner.data();
  std::vector<uint32_t>& tstart = nl.tstart;
  tstart.resize(n() + 1);
  resize_for_overwrite(nl.tpos, npairs);
  uint32_t* const tpos = nl.tpos.data();
  const size_t np = n();
#pragma omp parallel
  {
    const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
    const size_t k0 = npairs * tid / nth, k1 = npairs * (tid + 1) / nth;
    uint32_t* cnt = tcount + size_t(tid) * np;
    std::fill(cnt, cnt + np, 0u);
    for (size_t k = k0; k < k1; ++k) ++cnt[partner[k]];
#pragma omp barrier
#pragma omp single
    {
      uint32_t acc = 0;
      for (size_t j = 0; j < np; ++j) {
        tstart[j] = acc;
        for (int t = 0; t < nth; ++t) {
          uint32_t& c = tcount[size_t(t) * np + j];
          const uint32_t here = c;
          c = acc;  // becomes thread t's cursor for j
          acc += here;
        }
      }
      tstart[np] = acc;
    }
    for (size_t k = k0; k < k1; ++k) {
      tpos[k] = cnt[partner[k]]++;
    }
  }
}

void NeighborList::build(const ParticleStore& p, const std::vector<uint32_t>& old_index,
                         ListBuildScratch scratch, std::vector<float> extra_skin) {
  const size_t n = p.size();
  if (!extra_skin.empty() && extra_skin.size() != n)
    throw std::invalid_argument("NeighborList::build: " + std::to_string(extra_skin.size()) +
                                " extra skins for " + std::to_string(n) + " particles");
  // All zero: none (the integrator's rebuild test then reads no extra skins).
  if (std::all_of(extra_skin.begin(), extra_skin.end(), [](float e) { return e == 0; }))
    extra_skin.clear();
  const double t_begin = omp_get_wtime();
  const bool had_list = !start.empty();
  // All of the build's scratch: the kept history, the grids, the search output, the transpose
  // counts (about 130 B per particle in the 55k bed); in the lent memory where it fits.
  Build b{*this, p, extra_skin.empty() ? nullptr : extra_skin.data(), Arena(scratch)};
  const KeptHistory old =
      keep_history(start, partner, spring, state, history, history_width_, b.arena);
  const double t_kept = omp_get_wtime();
  Levels levels = b.sort_into_levels();
  b.place_grids(levels);
  const double t_grids = omp_get_wtime();
  const SearchOutput found = b.search(levels);
  own_scratch_bytes_ = b.arena.own_bytes() + found.spill_bytes();
  b.size_lists();
  const double t_search = omp_get_wtime();
  b.copy_lists(found, old, old_index, had_list);
  const double t_history = omp_get_wtime();
  b.transpose(found.tcount);

  x_at_build_.resize(n);
  const int64_t nn = static_cast<int64_t>(n);
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < nn; ++i) x_at_build_[i] = p.x[i];
  extra_skin_ = std::move(extra_skin);
  ++builds_;
  const double t_end = omp_get_wtime();
  build_times.keep += t_kept - t_begin;
  build_times.grids += t_grids - t_kept;
  build_times.search += t_search - t_grids;
  build_times.history += t_history - t_search;
  build_times.transpose += t_end - t_history;
}

size_t NeighborList::memory_bytes() const {
  auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return bytes(start) + bytes(partner) + bytes(spring) + bytes(state) + bytes(history) +
         bytes(tstart) + bytes(tpos) + bytes(x_at_build_) + bytes(extra_skin_) + bytes(level_) +
         bytes(chunk_thread_) + bytes(chunk_offset_);
}

}  // namespace pellet
