#include "scene/cell_speed.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "geometry/pan_motion.hpp"

namespace pellet {

CellSpeedField::CellSpeedField(double cell, double half_extent) : cell_(cell), x0_(-half_extent) {
  if (!(cell > 0) || !(half_extent > 0))
    throw std::invalid_argument("CellSpeedField: cell and half_extent must be > 0");
  n_ = int(std::ceil(2 * half_extent / cell - 1e-9));  // as viz::RunAnalyzer
  sum_.assign(size_t(n_) * n_, 0.0);
  count_.assign(size_t(n_) * n_, 0);
}

void CellSpeedField::add(const Vec3& x_world, const Vec3& v_world, double tilt,
                         const Vec3& origin) {
  const Vec3 p = tilt_rotation(tilt).transposed() * (x_world - origin);
  const double fi = std::floor((p.x - x0_) / cell_), fj = std::floor((p.y - x0_) / cell_);
  if (!(fi >= 0 && fi < n_ && fj >= 0 && fj < n_)) return;  // also NaN
  const size_t k = size_t(fj) * n_ + size_t(fi);
  sum_[k] += norm(v_world);
  ++count_[k];
}

std::vector<double> CellSpeedField::means() const {
  std::vector<double> m(sum_.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t k = 0; k < m.size(); ++k)
    if (count_[k] > 0) m[k] = sum_[k] / double(count_[k]);
  return m;
}

int CellSpeedField::occupied() const {
  int n = 0;
  for (long c : count_) n += c > 0;
  return n;
}

double cell_speed_rel_l2(const CellSpeedField& a, const CellSpeedField& ref, int* shared) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (shared) *shared = 0;
  if (a.n() != ref.n() || a.cell() != ref.cell() || a.x0() != ref.x0()) return nan;
  const std::vector<double> ma = a.means(), mr = ref.means();
  double num = 0, den = 0;
  int both = 0;
  for (size_t k = 0; k < ma.size(); ++k)
    if (a.samples()[k] > 0 && ref.samples()[k] > 0) {
      num += (ma[k] - mr[k]) * (ma[k] - mr[k]);
      den += mr[k] * mr[k];
      ++both;
    }
  if (shared) *shared = both;
  return both > 0 && den > 0 ? std::sqrt(num / den) : nan;
}

}  // namespace pellet
