// Verlet neighbour list with a skin over a hierarchy of cell grids (one grid per size level),
// so that a 16:1 size ratio costs no more than a monodisperse bed. Per-pair contact history
// (tangential spring, contact and bridge state) is stored parallel to the list and carried
// over when the list is rebuilt.
//
// Levels: particles are grouped by radius, level k holding radii in (r_max 2^-(k+1), r_max 2^-k].
// Level k's grid has cells of 2 rmax_k + skin + reach. A pair (i, j) is owned (stored in the
// list of) the particle of the larger level (smaller level index); on one level by the particle
// in the smaller cell ((x, y, z) order: a half stencil), in one cell by the smaller index. Each
// particle builds its own list, so the build is parallel and its result does not depend on the
// thread count. Cost: O(N) per build on average.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "core/particles.hpp"

namespace pellet {

// Bits of the per-pair state byte.
enum PairStateBits : uint8_t {
  kTouching = 1,     // surfaces overlapped at the last force evaluation
  kBridgeAlive = 2,  // a liquid bridge exists (formed at first touch, see liquid/)
};

// Resizes v to n for the caller to overwrite every element (the per-pair arrays a list build
// refills). Growing, it frees the old buffer before it allocates n + 1/8: std::vector::reserve
// would hold both while it copies contents nobody reads (the step's peak heap), and
// std::vector::resize would double the capacity when a list grows by a single pair.
template <class T>
void resize_for_overwrite(std::vector<T>& v, size_t n) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n + n / 8);
  }
  v.resize(n);
}

// Memory NeighborList::build may overwrite for its scratch (the kept history, the cell grids,
// the search output, the transpose counts: about 130 B per particle in the 55k paper bed), e.g.
// a buffer whose contents are dead while the list is rebuilt: the stepper lends its partner
// shares (48 B per listed pair), which it zeroes after the build. What does not fit, the build
// allocates for itself and frees when done.
struct ListBuildScratch {
  void* data = nullptr;
  size_t bytes = 0;
};

// Extra skins (m, one per particle) that follow the particles' speeds (m/s): a particle faster
// than v_q, the `quantile` of the speeds, gets e = (skin / 2) (v / v_q - 1), at most max_extra,
// so that it uses up its share of the rebuild rule's budget, skin / 2 + e, no sooner than a
// particle at v_q uses skin / 2. The list then lasts about skin / (2 v_q) instead of
// skin / (v_1 + v_2), set by the two fastest particles. Deterministic (a serial selection).
std::vector<float> speed_extra_skin(const std::vector<float>& speed, double skin, double quantile,
                                    double max_extra);

class NeighborList {
 public:
  // skin: extra distance (m) beyond contact kept in the list; the list is rebuilt when two
  // particles together may have closed a gap of skin since the last build (the two largest
  // displacements sum to more than skin, needs_rebuild_given). reach: extra interaction range
  // (m) beyond touching, e.g. the largest liquid-bridge rupture gap; 0 for dry scenes.
  void configure(double skin, double reach) {
    skin_ = skin;
    reach_ = reach;
    type_reach_.clear();
    n_types_ = 0;
  }
  // Per pair of particle types (n_types x n_types, symmetric): the extra range of that pair,
  // e.g. its bridge rupture gap; a wet scene's small-small pairs reach far less than
  // large-large ones, and their lists stay short.
  void configure(double skin, std::vector<double> type_pair_reach, int n_types) {
    skin_ = skin;
    type_reach_ = std::move(type_pair_reach);
    n_types_ = n_types;
    reach_ = 0;
    for (double r : type_reach_) reach_ = std::max(reach_, r);
  }
  double skin() const { return skin_; }
  // Changes the skin, keeping the reach; the next step rebuilds the list.
  void set_skin(double skin) {
    skin_ = skin;
    x_at_build_.clear();
    extra_skin_.clear();
  }
  double reach() const { return reach_; }  // the largest reach
  double reach(uint16_t ti, uint16_t tj) const {
    return n_types_ ? type_reach_[size_t(ti) * n_types_ + tj] : reach_;
  }

  // Builds the list for the current positions. History of pairs that were in the previous
  // list is carried over; `old_index` (optional) maps each current particle index to its index
  // at the previous build (after a reordering), empty = identity. `extra_skin` (optional, one
  // per particle, m, >= 0; empty = none): particle i's own skin beyond the list's, so the pair
  // (i, j) is listed while its gap is under skin + reach + e_i + e_j (speed_extra_skin gives a
  // fast particle more, so it does not use up the skin for all; see needs_rebuild_given).
  void build(const ParticleStore& p, const std::vector<uint32_t>& old_index = {},
             ListBuildScratch scratch = {}, std::vector<float> extra_skin = {});

  // True when the list may miss an interacting pair, given the two largest of d_i - e_i since
  // the last build summed (m; d_i: particle i's displacement, e_i: its extra skin, 0 for most;
  // the integrator measures them while it moves the particles). A pair left out had a gap of at
  // least skin + reach + e_i + e_j at the build; it shrinks by at most d_i + d_j, so it is still
  // out of reach while (d_i - e_i) + (d_j - e_j) <= skin. Without extra skins this is the two
  // largest displacements summed. (The usual rule, 2 d_1 > skin, rebuilds as often when every
  // particle moves alike and sooner when one moves fastest, e.g. a particle in flight.)
  bool needs_rebuild_given(double top_two_sum) const { return top_two_sum > skin_; }
  // Positions at the last build (empty before the first).
  const std::vector<Vec3>& positions_at_build() const { return x_at_build_; }
  // The extra skins of the last build, one per particle (m), or empty where all are 0.
  const std::vector<float>& extra_skin() const { return extra_skin_; }

  size_t num_particles() const { return start.empty() ? 0 : start.size() - 1; }
  size_t num_pairs() const { return partner.size(); }
  size_t builds() const { return builds_; }
  // Bytes of scratch the last build allocated for itself: 0 when the lent memory
  // (ListBuildScratch) held it all.
  size_t own_scratch_bytes() const { return own_scratch_bytes_; }
  // Wall-clock seconds spent in the phases of build(), accumulated (for the benchmark).
  struct BuildTimes {
    double keep = 0, grids = 0, search = 0, history = 0, transpose = 0;
  };
  BuildTimes build_times;

  // CSR list: pairs of particle i are [start[i], start[i+1]), partner[k] is j.
  std::vector<uint32_t> start, partner;
  // Per-pair history, parallel to `partner`.
  // Tangential spring xi (m), world frame; zero (+0.0) while state is 0: the force stage
  // clears both together and a checkpoint must hold to it (io/checkpoint.cpp checks), so a
  // rebuild carries over only pairs with a state bit.
  std::vector<Vec3> spring;
  std::vector<uint8_t> state;  // PairStateBits
  // The contact model's own per-pair history beyond the spring (its laws declare it, e.g. the
  // rolling spring of core/rolling_resistance.hpp): history_width() Vec3 per pair, pair k's at
  // [k w, (k + 1) w); zero while state is 0 and carried over a rebuild as the spring is. Empty
  // for a width of 0, the default.
  std::vector<Vec3> history;
  int history_width() const { return history_width_; }
  // Sets the width (0 to 4); the next build sizes `history` for it.
  void set_history_width(int width);
  // Transpose: the pairs in which particle j is the partner occupy the slots
  // [tstart[j], tstart[j+1]) of the transposed order, pair indices ascending; pair k sits at
  // slot tpos[k], so the force stage can write each pair's contribution to its partner where
  // the partner reads it contiguously.
  std::vector<uint32_t> tstart, tpos;
  // The pair index of each transposed slot (the inverse of tpos; for checkpoints and tests).
  std::vector<uint32_t> transposed_pairs() const {
    std::vector<uint32_t> tpair(tpos.size());
    for (size_t k = 0; k < tpos.size(); ++k) tpair[tpos[k]] = static_cast<uint32_t>(k);
    return tpair;
  }
  // Sets tpos from the pair index of each transposed slot (a checkpoint's tpair).
  void set_transposed_pairs(const std::vector<uint32_t>& tpair) {
    tpos.resize(tpair.size());
    for (size_t q = 0; q < tpair.size(); ++q) tpos[tpair[q]] = static_cast<uint32_t>(q);
  }

  // Visits every listed pair (i, j, pair index) serially; for tests and diagnostics.
  template <class Fn>
  void for_each_pair(Fn&& fn) const {
    const size_t n = num_particles();
    for (size_t i = 0; i < n; ++i)
      for (uint32_t k = start[i]; k < start[i + 1]; ++k)
        fn(static_cast<uint32_t>(i), partner[k], k);
  }

  // Pair index of (i, j) in the list, or -1.
  int64_t find(uint32_t i, uint32_t j) const;

  // Memory held (bytes), for the benchmark's per-particle figure.
  size_t memory_bytes() const;

  // Checkpoint hook (io/checkpoint.cpp): the private state a resumed run needs to continue bit
  // for bit. The public arrays above are saved directly; the scratch buffers need not be.
  struct Snapshot {
    double skin = 0, reach = 0;
    std::vector<double> type_reach;
    int n_types = 0;
    uint64_t builds = 0;
    std::vector<Vec3> x_at_build;
    std::vector<float> extra_skin;
  };
  Snapshot snapshot() const {
    return {skin_, reach_, type_reach_, n_types_, builds_, x_at_build_, extra_skin_};
  }
  void restore(Snapshot s) {
    skin_ = s.skin;
    reach_ = s.reach;
    type_reach_ = std::move(s.type_reach);
    n_types_ = s.n_types;
    builds_ = static_cast<size_t>(s.builds);
    x_at_build_ = std::move(s.x_at_build);
    extra_skin_ = std::move(s.extra_skin);
  }

 private:
  // One build's steps (neighbor_list.cpp): the levels and their grids, the search, the lists
  // with their history carried over, the transpose.
  struct Build;
  double skin_ = 0, reach_ = 0;
  std::vector<double> type_reach_;
  int n_types_ = 0;
  int history_width_ = 0;
  size_t builds_ = 0, own_scratch_bytes_ = 0;
  std::vector<Vec3> x_at_build_;
  std::vector<float> extra_skin_;
  // Kept between builds: the search chunks' threads and offsets, each particle's level.
  std::vector<uint32_t> chunk_thread_, chunk_offset_;
  std::vector<uint8_t> level_;
};

}  // namespace pellet
