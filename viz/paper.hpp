// The measures of the paper's Figs 7-8 that analysis.hpp lacks, on in-memory data (no file I/O):
// the coarse particles' passes (rise with the pan wall, fall over the bed surface) with the highest
// point of each, the particles held on the pan by wall bridges outside the bed, and the difference
// of two velocity maps. Definitions in viz/README.md ("Passes", "Adhesion"). SI units.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "viz/analysis.hpp"

namespace pellet::viz {

// ---- Passes ----
// A pass of a coarse particle is one rise with the pan wall and fall over the bed surface: from a
// trough of its height h(t) over a peak to the next trough. Troughs and peaks alternate, each
// confirmed once h has moved `rise` away from it (a zig-zag filter), so wobbles smaller than
// that do not split a pass.
struct Pass {
  std::int64_t id = 0;
  int size_class = 0;
  double radius = 0;                                // m
  double t_start = 0, t_end = 0;                    // s: the troughs that bound the pass
  double max_height = 0;                            // m: the peak between them
  double t_of_max = 0;                              // s
  double cycle() const { return t_end - t_start; }  // s: one rise and fall
};

// The complete passes of every particle in `samples` (any order), by id then time. `rise` is
// rise_diameters times the particle's diameter. A gap of more than `max_gap` s between two
// samples of a particle (it left the pan) starts its record afresh.
std::vector<Pass> find_passes(const std::vector<TrajectorySample>& samples,
                              double rise_diameters = 1.0, double max_gap = 0.1);

// Mean, sample standard deviation and standard error (sd / sqrt(n)) of values; sd and se are NaN
// for fewer than two values, all three for none.
struct MeanSpread {
  double mean, sd, se;
};
MeanSpread mean_and_spread(const std::vector<double>& values);

struct PassStats {
  std::size_t passes = 0, particles = 0;
  double mean_height = 0, sd_height = 0, se_height = 0;  // m; se = sd / sqrt(passes)
  double mean_cycle = 0, se_cycle = 0;                   // s
};
// Per size class; the means are NaN for a class without passes.
std::map<int, PassStats> pass_stats(const std::vector<Pass>& passes);

// ---- Adhesion ----
struct AdhesionOptions {
  double bed_cell = 0.02;        // m: pan-plane squares of the local bed height
  double bed_min_height = 8e-3;  // m: a square whose top (max z_tilt + r) is lower is off the bed
  double upslope = 0.05;         // m: "up-slope of the centre" means y_tilt beyond this
};

struct AdhesionSample {
  double time = 0;
  // Per size class: held by a wall bridge in a square off the bed; touching the pan there (with or
  // without a bridge); any particle more than `upslope` up-slope of the pan centre.
  std::map<int, long> held, on_wall_off_bed, upslope;
  long held_total = 0, on_wall_off_bed_total = 0, upslope_total = 0;
};

// Needs the frame's `wall` array (bits 1 touching, 2 wall bridge; `pelletizer run` writes it);
// throws naming the file without it.
AdhesionSample adhesion_of_frame(const ParticleFrame& f, const AdhesionOptions& opt = {});

// ---- Velocity maps ----
// Root mean square of a.normalised - b.normalised over the cells filled in both (NaN when none).
double map_rms_difference(const VelocityMap& a, const VelocityMap& b);
// Centre (x_tilt, y_tilt) of the cells whose normalised speed is >= threshold, weighted by it:
// where the class moves fastest. NaN when the map is empty.
std::array<double, 2> map_fast_centre(const VelocityMap& m, double threshold = 0.8);

}  // namespace pellet::viz
