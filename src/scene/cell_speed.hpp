// The paper's velocity distribution (model.md sec. 6) as an accuracy observable: mean particle
// speed per square cell of the pan plane, accumulated over samples of a run, and the relative
// L2 error of two such fields. Same frame and cells as viz/analysis.hpp (which is not linked
// here): p_tilt = Rx(beta)^T (x_world - pan_origin), the pan's tilted but non-spinning frame,
// looking along the axis; cell (i, j) covers x_tilt in [x0 + i cell, x0 + (i+1) cell), same in
// y, x0 = -half_extent; index j * n + i; speed |v| (m/s; that frame does not rotate, so world
// and frame speeds agree). Unlike viz, all size classes are pooled into one field.
#pragma once
#include <vector>

#include "geometry/vec3.hpp"

namespace pellet {

class CellSpeedField {
 public:
  // cell (m) > 0, half_extent (m) > 0: n = ceil(2 half_extent / cell) cells per axis.
  explicit CellSpeedField(double cell = 0.02, double half_extent = 0.16);

  // One particle sample: world position and velocity, pan tilt beta (rad) and origin (m).
  // Points outside the grid (or not finite) are ignored.
  void add(const Vec3& x_world, const Vec3& v_world, double tilt, const Vec3& origin);

  int n() const { return n_; }
  double cell() const { return cell_; }
  double x0() const { return x0_; }
  const std::vector<long>& samples() const { return count_; }
  // Mean speed per cell (m/s), NaN where no sample fell.
  std::vector<double> means() const;
  // Cells with at least one sample.
  int occupied() const;

 private:
  double cell_, x0_;
  int n_;
  std::vector<double> sum_;
  std::vector<long> count_;
};

// Relative L2 error of field a against the reference, over the cells occupied in both:
// sqrt(sum (a_c - r_c)^2 / sum r_c^2). NaN when the grids differ or no cell is shared (or the
// reference is zero there). *shared, if given, receives the number of shared cells.
double cell_speed_rel_l2(const CellSpeedField& a, const CellSpeedField& ref, int* shared = nullptr);

}  // namespace pellet
