#include "viz/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "geometry/pan_motion.hpp"
#include "io/frame_schema.hpp"
#include "viz/series_io.hpp"

namespace pellet::viz {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_or_nan(double sum, std::size_t n) { return n ? sum / static_cast<double>(n) : kNaN; }

// Key of the square cell holding pan-plane point (x, y); points far outside any pan (or not
// finite) share one extra key instead of overflowing the integer conversion.
std::int64_t cell_key(double x, double y, double cell) {
  const double fi = std::floor(x / cell), fj = std::floor(y / cell);
  if (!(std::fabs(fi) < 1e6 && std::fabs(fj) < 1e6))
    return std::numeric_limits<std::int64_t>::min();
  const auto i = static_cast<std::int64_t>(fi), j = static_cast<std::int64_t>(fj);
  return (i + (1 << 20)) * (std::int64_t(1) << 22) + (j + (1 << 20));
}
}  // namespace

Vec3 to_tilt_frame(const Vec3& p_world, double tilt, const Vec3& origin) {
  return tilt_rotation(tilt).transposed() * (p_world - origin);
}

Vec3 dir_to_tilt_frame(const Vec3& v_world, double tilt) {
  return tilt_rotation(tilt).transposed() * v_world;
}

HeightStats height_stats(std::vector<double> v) {
  HeightStats s;
  s.count = v.size();
  if (v.empty()) {
    s.mean = s.min = s.max = s.p50 = s.p90 = s.p95 = kNaN;
    return s;
  }
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  s.min = v.front();
  s.max = v.back();
  s.p50 = percentile_of_sorted(v, 0.5);
  s.p90 = percentile_of_sorted(v, 0.9);
  s.p95 = percentile_of_sorted(v, 0.95);
  return s;
}

double percentile_of_sorted(const std::vector<double>& v, double q) {
  if (v.empty()) return kNaN;
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

MaxHeightResult max_heights(const std::vector<TrajectorySample>& samples) {
  std::map<std::int64_t, ParticleMaxHeight> best;
  for (const auto& s : samples) {
    auto it = best.find(s.id);
    if (it == best.end())
      best.emplace(s.id, ParticleMaxHeight{s.id, s.size_class, s.radius, s.height, s.time, s.tilt});
    else if (s.height > it->second.max_height) {
      it->second.max_height = s.height;
      it->second.time_of_max = s.time;
      it->second.tilt_at_max = s.tilt;
    }
  }
  MaxHeightResult r;
  std::vector<double> all;
  std::map<int, std::vector<double>> by;
  for (const auto& [id, p] : best) {
    r.particles.push_back(p);
    all.push_back(p.max_height);
    by[p.size_class].push_back(p.max_height);
  }
  r.all = height_stats(all);
  for (auto& [c, v] : by) r.by_class[c] = height_stats(v);
  return r;
}

BedTops bed_tops(const ParticleFrame& f, double bed_cell) {
  require_arrays(f, {frame::kRadius, frame::kPanTilt});
  if (!(bed_cell > 0)) throw std::invalid_argument("bed_tops: bed_cell must be > 0");
  const Mat3 rt = tilt_rotation(f.pan_tilt).transposed();
  BedTops b;
  b.tilt.resize(f.size());
  b.top.resize(f.size());
  std::vector<std::int64_t> key(f.size());
  std::unordered_map<std::int64_t, double> top;  // cell -> max(z_tilt + r)
  for (std::size_t i = 0; i < f.size(); ++i) {
    b.tilt[i] = rt * (f.position[i] - f.pan_origin);
    key[i] = cell_key(b.tilt[i].x, b.tilt[i].y, bed_cell);
    const double t = b.tilt[i].z + f.radius[i];
    auto [it, fresh] = top.emplace(key[i], t);
    if (!fresh) it->second = std::max(it->second, t);
  }
  for (std::size_t i = 0; i < f.size(); ++i) b.top[i] = top[key[i]];
  return b;
}

std::vector<double> normalised_depths(const ParticleFrame& f, double bed_cell) {
  const BedTops b = bed_tops(f, bed_cell);
  std::vector<double> d(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double h = b.top[i];
    d[i] = h > 0 ? std::clamp(1.0 - b.tilt[i].z / h, 0.0, 1.0) : 0.0;
  }
  return d;
}

SegregationSample segregation_of_frame(const ParticleFrame& f, const AnalysisOptions& opt) {
  require_arrays(f, {frame::kRadius, frame::kSizeClass, frame::kPanTilt});
  const std::vector<double> d = normalised_depths(f, opt.bed_cell);
  const Mat3 rt = tilt_rotation(f.pan_tilt).transposed();
  struct Acc {
    std::size_t n = 0;
    double diam = 0, s = 0, d = 0;
  };
  std::map<int, Acc> by;
  Acc coarse, fine;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double s = downslope_coordinate(rt * (f.position[i] - f.pan_origin));
    Acc& a = by[f.size_class[i]];
    Acc& g = f.radius[i] >= opt.coarse_min_radius ? coarse : fine;
    for (Acc* x : {&a, &g}) {
      x->n++;
      x->diam += 2 * f.radius[i];
      x->s += s;
      x->d += d[i];
    }
  }
  SegregationSample out;
  out.time = f.time;
  for (const auto& [c, a] : by) out.classes.push_back({c, a.diam / a.n, a.n, a.s / a.n, a.d / a.n});
  out.coarse_norm_depth = mean_or_nan(coarse.d, coarse.n);
  out.fine_norm_depth = mean_or_nan(fine.d, fine.n);
  out.coarse_downslope = mean_or_nan(coarse.s, coarse.n);
  out.fine_downslope = mean_or_nan(fine.s, fine.n);
  out.index_depth = out.fine_norm_depth - out.coarse_norm_depth;
  out.index_downslope = out.coarse_downslope - out.fine_downslope;
  return out;
}

RunAnalyzer::RunAnalyzer(const AnalysisOptions& opt) : opt_(opt) {
  if (!(opt.cell > 0) || !(opt.half_extent > 0) || !(opt.bed_cell > 0))
    throw std::invalid_argument("analysis: cell, half_extent and bed_cell must be > 0");
  n_ = static_cast<int>(std::ceil(2 * opt.half_extent / opt.cell - 1e-9));
}

void RunAnalyzer::add(const ParticleFrame& f) {
  require_arrays(
      f, {frame::kRadius, frame::kId, frame::kSizeClass, frame::kVelocity, frame::kPanTilt});
  if (f.time < opt_.t_min || f.time > opt_.t_max) return;
  ++frames_;
  const Mat3 rt = tilt_rotation(f.pan_tilt).transposed();
  const double x0 = -opt_.half_extent;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3 p = rt * (f.position[i] - f.pan_origin);
    Cells& c = cells_[f.size_class[i]];
    if (c.sum.empty()) {
      c.sum.assign(static_cast<std::size_t>(n_) * n_, 0.0);
      c.count.assign(static_cast<std::size_t>(n_) * n_, 0);
    }
    c.diameter_sum += 2 * f.radius[i];
    c.particles++;
    const double fi = std::floor((p.x - x0) / opt_.cell), fj = std::floor((p.y - x0) / opt_.cell);
    if (fi >= 0 && fi < n_ && fj >= 0 && fj < n_) {  // false for NaN too
      const size_t k = static_cast<size_t>(fj) * n_ + static_cast<size_t>(fi);
      c.sum[k] += norm(f.velocity[i]);
      c.count[k]++;
    }
    if (f.radius[i] >= opt_.coarse_min_radius)
      traj_.push_back({f.time, f.id[i], f.size_class[i], f.radius[i], p,
                       height_above_centre(f.position[i], f.pan_origin), rt * f.velocity[i]});
  }
  seg_.push_back(segregation_of_frame(f, opt_));
}

RunAnalysis RunAnalyzer::result() const {
  RunAnalysis r;
  r.frames_used = frames_;
  r.trajectories = traj_;
  r.heights = max_heights(traj_);
  for (const auto& [cls, c] : cells_) {
    VelocityMap m;
    m.size_class = cls;
    m.diameter = c.particles ? c.diameter_sum / c.particles : 0;
    m.nx = m.ny = n_;
    m.x0 = m.y0 = -opt_.half_extent;
    m.cell = opt_.cell;
    m.samples = c.count;
    m.mean_speed.assign(c.sum.size(), kNaN);
    m.normalised.assign(c.sum.size(), kNaN);
    for (std::size_t k = 0; k < c.sum.size(); ++k)
      if (c.count[k] >= std::max(1, opt_.min_samples)) {
        m.mean_speed[k] = c.sum[k] / c.count[k];
        m.max_mean_speed = std::max(m.max_mean_speed, m.mean_speed[k]);
      }
    for (std::size_t k = 0; k < c.sum.size(); ++k)
      if (!std::isnan(m.mean_speed[k]))
        m.normalised[k] = m.max_mean_speed > 0 ? m.mean_speed[k] / m.max_mean_speed : 0.0;
    r.velocity.push_back(std::move(m));
  }
  r.segregation = seg_;
  SegregationSummary& s = r.segregation_summary;
  std::size_t nd = 0, ns = 0;
  for (const auto& x : seg_) {
    if (!std::isnan(x.index_depth)) s.mean_index_depth += x.index_depth, ++nd;
    if (!std::isnan(x.index_downslope)) s.mean_index_downslope += x.index_downslope, ++ns;
  }
  s.frames = seg_.size();
  s.mean_index_depth = nd ? s.mean_index_depth / nd : kNaN;
  s.mean_index_downslope = ns ? s.mean_index_downslope / ns : kNaN;
  s.final_index_depth = seg_.empty() ? kNaN : seg_.back().index_depth;
  s.final_index_downslope = seg_.empty() ? kNaN : seg_.back().index_downslope;
  return r;
}

RunAnalysis analyze_frames(const std::vector<ParticleFrame>& frames, const AnalysisOptions& opt) {
  RunAnalyzer a(opt);
  for (const auto& f : frames) a.add(f);
  return a.result();
}

}  // namespace pellet::viz
