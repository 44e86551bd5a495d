// The paper's measurements (model.md sec. 6) on in-memory frames; no file I/O here
// (analysis_io.hpp reads runs and writes CSV / plots). SI units: m, s, m/s.
//
// Frames. World: gravity -z. Pan "tilted, non-spinning frame" (the paper's view along the axis):
//   p_tilt = Rx(beta)^T (p_world - pan_origin), beta = pan_tilt.
// Its z is the distance from the pan bottom along the axis; x-y is the pan plane. World -z
// expressed in it is (0, -sin beta, -cos beta), so the down-slope direction of the pan bottom is
// -y_tilt and the up-slope direction +y_tilt (x_tilt is horizontal).
//
// Definitions chosen here (documented in viz/README.md):
// - height: elevation of the sphere centre above the centre of the pan bottom along the world
//   vertical, h = z_world - pan_origin.z = sin(beta) y_tilt + cos(beta) z_tilt. The up-slope
//   coordinate y_tilt is reported next to it.
// - coarse particles: radius >= coarse_min_radius (default 3.5 mm: the 8 and 16 mm classes).
// - normalised depth of a particle: d = 1 - z_tilt / h_bed, h_bed = max(z_tilt + r) over the
//   particles in the same pan-plane square cell (bed_cell, default 2 cm): 0 at the free surface,
//   1 at the pan bottom.
// - segregation index S_depth = <d>_fine - <d>_coarse (number means over particles of a frame):
//   > 0 when coarse particles ride nearer the free surface than fines (the paper's finding),
//   0 when mixed, in (-1, 1). S_downslope = <s>_coarse - <s>_fine (m), s = -y_tilt the
//   down-slope coordinate: > 0 when coarse particles gather on the lower side.
#pragma once
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "viz/frame.hpp"

namespace pellet::viz {

// p_tilt = Rx(tilt)^T (p_world - origin) (uses pellet::tilt_rotation).
Vec3 to_tilt_frame(const Vec3& p_world, double tilt, const Vec3& origin);
// Direction vectors (not points) from the world into the tilted frame: Rx(tilt)^T v.
Vec3 dir_to_tilt_frame(const Vec3& v_world, double tilt);
// Down-slope coordinate s = -y_tilt (m): grows towards the lowest point of the pan bottom.
inline double downslope_coordinate(const Vec3& p_tilt) { return -p_tilt.y; }
// Height h = z_world - origin.z (m), see the header comment.
inline double height_above_centre(const Vec3& p_world, const Vec3& origin) {
  return p_world.z - origin.z;
}

struct AnalysisOptions {
  double coarse_min_radius = 3.5e-3;  // m: radius >= this is "coarse"
  double cell = 0.02;                 // m: square cells of the velocity map
  double half_extent = 0.16;          // m: velocity map covers [-half_extent, half_extent]^2
  double bed_cell = 0.02;             // m: cells for the local bed height (normalised depth)
  // s: frames before this are skipped (start-up transient). NaN (the default): analyze_run
  // skips the settling, taking particles.settle_time from the run's scene.cfg (0 without one).
  double t_min = std::numeric_limits<double>::quiet_NaN();
  double t_max = std::numeric_limits<double>::infinity();  // s: frames after this are skipped
  int min_samples = 1;  // cells with fewer samples are empty (NaN)
};

// ---- Trajectories and maximum height of the coarse particles ----
struct TrajectorySample {
  double time;  // s
  std::int64_t id;
  int size_class;
  double radius;  // m
  Vec3 tilt;      // position in the tilted frame (m)
  double height;  // m, see header
  Vec3 velocity;  // m/s, in the tilted frame
};

struct ParticleMaxHeight {
  std::int64_t id;
  int size_class;
  double radius;
  double max_height;   // m
  double time_of_max;  // s
  Vec3 tilt_at_max;    // m
};

// Statistics over particles of their maximum height. Percentiles interpolate linearly between
// order statistics (p = (n-1) q, like numpy's default).
struct HeightStats {
  std::size_t count = 0;
  double mean = 0, min = 0, max = 0, p50 = 0, p90 = 0, p95 = 0;  // m; all NaN when count == 0
};

struct MaxHeightResult {
  std::vector<ParticleMaxHeight> particles;  // sorted by id
  HeightStats all;                           // over every coarse particle
  std::map<int, HeightStats> by_class;       // per size_class
};

HeightStats height_stats(std::vector<double> values);
// Percentile q in [0, 1] of sorted values, interpolated as in height_stats (NaN when empty).
double percentile_of_sorted(const std::vector<double>& sorted, double q);
MaxHeightResult max_heights(const std::vector<TrajectorySample>& samples);

// ---- Velocity distribution ----
// Mean speed |v| (m/s, world = tilted frame speed: that frame does not rotate) of the particles of
// one size class whose centre lies in each pan-plane cell, over all frames; normalised by the
// largest cell mean of that class. Cell (i, j) covers x in [x0 + i cell, x0 + (i+1) cell), same
// in y; values are row-major, index j * nx + i; empty cells are NaN.
struct VelocityMap {
  int size_class = 0;
  double diameter = 0;  // m, mean 2 r of the class
  int nx = 0, ny = 0;
  double x0 = 0, y0 = 0, cell = 0;
  std::vector<double> mean_speed, normalised;
  std::vector<long> samples;
  double max_mean_speed = 0;
};

// ---- Segregation ----
struct ClassSegregation {
  int size_class;
  double diameter;  // m
  std::size_t count;
  double mean_downslope;   // m, <s>
  double mean_norm_depth;  // <d>
};

struct SegregationSample {
  double time = 0;
  std::vector<ClassSegregation> classes;              // by size_class ascending
  double coarse_norm_depth = 0, fine_norm_depth = 0;  // NaN when a group is empty
  double coarse_downslope = 0, fine_downslope = 0;    // m
  double index_depth = 0;                             // S_depth
  double index_downslope = 0;                         // S_downslope, m
};

// Every particle of the frame in the tilted frame, and the top (max z_tilt + r over the particles
// of its bed_cell square of the pan plane) of the bed where it lies. Needs radius and the pan pose.
struct BedTops {
  std::vector<Vec3> tilt;   // m
  std::vector<double> top;  // m
};
BedTops bed_tops(const ParticleFrame& f, double bed_cell);

// Normalised depth d of every particle of the frame (see header). Needs pan_tilt/pan_origin.
std::vector<double> normalised_depths(const ParticleFrame& f, double bed_cell);
SegregationSample segregation_of_frame(const ParticleFrame& f, const AnalysisOptions& opt);

struct SegregationSummary {
  std::size_t frames = 0;
  double mean_index_depth = 0, mean_index_downslope = 0;    // time means over the frames
  double final_index_depth = 0, final_index_downslope = 0;  // last frame
};

// ---- Everything, accumulated frame by frame (frames need not be kept in memory) ----
struct RunAnalysis {
  std::vector<TrajectorySample> trajectories;
  MaxHeightResult heights;
  std::vector<VelocityMap> velocity;  // one per size class, ascending size_class
  std::vector<SegregationSample> segregation;
  SegregationSummary segregation_summary;
  std::size_t frames_used = 0;
  double t_min = 0;        // s: the first time analysed
  std::string t_min_from;  // where t_min came from: "--t-min", "scene.cfg settle_time", "default"
};

class RunAnalyzer {
 public:
  explicit RunAnalyzer(const AnalysisOptions& opt = {});
  // Throws (naming f.source) when the frame lacks radius, id, size_class, velocity or the pan
  // pose. Frames with time < t_min are ignored.
  void add(const ParticleFrame& f);
  RunAnalysis result() const;

 private:
  struct Cells {
    std::vector<double> sum;
    std::vector<long> count;
    double diameter_sum = 0;
    long particles = 0;
  };
  AnalysisOptions opt_;
  int n_ = 0;
  std::map<int, Cells> cells_;
  std::vector<TrajectorySample> traj_;
  std::vector<SegregationSample> seg_;
  std::size_t frames_ = 0;
};

RunAnalysis analyze_frames(const std::vector<ParticleFrame>& frames,
                           const AnalysisOptions& opt = {});

}  // namespace pellet::viz
