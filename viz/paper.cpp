#include "viz/paper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/frame_schema.hpp"
#include "viz/series_io.hpp"

namespace pellet::viz {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

namespace {
// The passes of one particle's samples, in time order, without gaps.
void passes_of_record(const std::vector<const TrajectorySample*>& v, double rise,
                      std::vector<Pass>& out) {
  if (v.size() < 3) return;
  struct Extreme {
    std::size_t i;
    bool peak;
  };
  std::vector<Extreme> ext;
  enum { Undecided, Rising, Falling } dir = Undecided;
  std::size_t hi = 0, lo = 0;  // the running highest and lowest sample since the last extreme
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double h = v[i]->height;
    if (h > v[hi]->height) hi = i;
    if (h < v[lo]->height) lo = i;
    if (dir != Falling && v[hi]->height - h >= rise) {  // a peak at hi, confirmed
      ext.push_back({hi, true});
      dir = Falling;
      lo = i;
    } else if (dir != Rising && h - v[lo]->height >= rise) {  // a trough at lo, confirmed
      ext.push_back({lo, false});
      dir = Rising;
      hi = i;
    }
  }
  // The record's first sample is where it begins, not a turning point.
  if (!ext.empty() && ext.front().i == 0) ext.erase(ext.begin());
  for (std::size_t k = 0; k + 2 < ext.size(); ++k) {
    if (ext[k].peak) continue;
    const TrajectorySample &a = *v[ext[k].i], &p = *v[ext[k + 1].i], &b = *v[ext[k + 2].i];
    out.push_back({a.id, a.size_class, a.radius, a.time, b.time, p.height, p.time});
  }
}
}  // namespace

std::vector<Pass> find_passes(const std::vector<TrajectorySample>& samples, double rise_diameters,
                              double max_gap) {
  std::map<std::int64_t, std::vector<const TrajectorySample*>> by_id;
  for (const auto& s : samples) by_id[s.id].push_back(&s);
  std::vector<Pass> out;
  for (auto& [id, v] : by_id) {
    std::stable_sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->time < b->time; });
    const double rise = rise_diameters * 2 * v.front()->radius;
    std::vector<const TrajectorySample*> record;
    for (const TrajectorySample* s : v) {
      if (!record.empty() && s->time - record.back()->time > max_gap) {
        passes_of_record(record, rise, out);
        record.clear();
      }
      record.push_back(s);
    }
    passes_of_record(record, rise, out);
  }
  return out;
}

MeanSpread mean_and_spread(const std::vector<double>& x) {
  if (x.empty()) return {kNaN, kNaN, kNaN};
  double s = 0, s2 = 0;
  for (double v : x) s += v, s2 += v * v;
  const double n = static_cast<double>(x.size());
  const double mean = s / n;
  if (x.size() < 2) return {mean, kNaN, kNaN};
  const double sd = std::sqrt(std::max(0.0, (s2 - n * mean * mean) / (n - 1)));
  return {mean, sd, sd / std::sqrt(n)};
}

std::map<int, PassStats> pass_stats(const std::vector<Pass>& passes) {
  std::map<int, std::vector<const Pass*>> by;
  for (const auto& p : passes) by[p.size_class].push_back(&p);
  std::map<int, PassStats> out;
  for (const auto& [c, v] : by) {
    std::vector<std::int64_t> ids;
    std::vector<double> heights, cycles;
    for (const Pass* p : v) {
      ids.push_back(p->id);
      heights.push_back(p->max_height);
      cycles.push_back(p->cycle());
    }
    std::sort(ids.begin(), ids.end());
    const MeanSpread h = mean_and_spread(heights), t = mean_and_spread(cycles);
    PassStats& s = out[c];
    s.passes = v.size();
    s.particles = static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
    s.mean_height = h.mean, s.sd_height = h.sd, s.se_height = h.se;
    s.mean_cycle = t.mean, s.se_cycle = t.se;
  }
  return out;
}

AdhesionSample adhesion_of_frame(const ParticleFrame& f, const AdhesionOptions& opt) {
  require_arrays(f, {frame::kRadius, frame::kSizeClass, frame::kPanTilt, frame::kWall});
  const BedTops b = bed_tops(f, opt.bed_cell);
  AdhesionSample a;
  a.time = f.time;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const int c = f.size_class[i];
    a.held[c] += 0, a.on_wall_off_bed[c] += 0, a.upslope[c] += 0;  // every class listed
    if (b.tilt[i].y > opt.upslope) ++a.upslope[c], ++a.upslope_total;
    if (b.top[i] >= opt.bed_min_height || f.wall[i] == 0) continue;
    ++a.on_wall_off_bed[c], ++a.on_wall_off_bed_total;
    if (f.wall[i] & 2) ++a.held[c], ++a.held_total;
  }
  return a;
}

double map_rms_difference(const VelocityMap& a, const VelocityMap& b) {
  const std::size_t n = std::min(a.normalised.size(), b.normalised.size());
  double s = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isnan(a.normalised[i]) && !std::isnan(b.normalised[i])) {
      const double d = a.normalised[i] - b.normalised[i];
      s += d * d;
      ++k;
    }
  return k ? std::sqrt(s / static_cast<double>(k)) : kNaN;
}

std::array<double, 2> map_fast_centre(const VelocityMap& m, double threshold) {
  double w = 0, x = 0, y = 0;
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      const double v = m.normalised[static_cast<std::size_t>(j) * m.nx + i];
      if (!(v >= threshold)) continue;  // NaN too
      w += v;
      x += v * (m.x0 + (i + 0.5) * m.cell);
      y += v * (m.y0 + (j + 0.5) * m.cell);
    }
  return w > 0 ? std::array<double, 2>{x / w, y / w} : std::array<double, 2>{kNaN, kNaN};
}

}  // namespace pellet::viz
