#include "viz/paper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "viz/series_io.hpp"

namespace pellet::viz {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

std::map<int, PassBands> pass_bands(const std::vector<TrajectorySample>& samples) {
  std::map<int, std::vector<double>> h;
  for (const auto& s : samples) h[s.size_class].push_back(s.height);
  std::map<int, PassBands> out;
  for (auto& [c, v] : h) {
    std::sort(v.begin(), v.end());
    out[c] = {percentile_of_sorted(v, 0.25), percentile_of_sorted(v, 0.75)};
  }
  return out;
}

std::vector<Pass> find_passes(const std::vector<TrajectorySample>& samples,
                              const std::map<int, PassBands>& bands, double max_gap) {
  std::map<std::int64_t, std::vector<const TrajectorySample*>> by_id;
  for (const auto& s : samples) by_id[s.id].push_back(&s);
  std::vector<Pass> out;
  for (auto& [id, v] : by_id) {
    std::stable_sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->time < b->time; });
    const auto band = bands.find(v.front()->size_class);
    if (band == bands.end()) continue;
    const PassBands b = band->second;
    bool started = false, was_low = false, been_high = false;
    Pass cur;
    double t_prev = -std::numeric_limits<double>::infinity();
    for (const TrajectorySample* s : v) {
      if (s->time - t_prev > max_gap) started = false;  // first sample, or it left and came back
      t_prev = s->time;
      const bool low = s->height < b.low;
      if (low && !was_low) {  // an entry into the low band
        if (started && been_high) {
          cur.t_end = s->time;
          out.push_back(cur);
        }
        if (!started || been_high) {
          started = true;
          been_high = false;
          cur = Pass{id, s->size_class, s->radius, s->time, s->time, s->height, s->time};
        }
      }
      was_low = low;
      if (!started) continue;
      if (s->height > b.high) been_high = true;
      if (s->height > cur.max_height) {
        cur.max_height = s->height;
        cur.t_of_max = s->time;
      }
    }
  }
  return out;
}

std::map<int, PassStats> pass_stats(const std::vector<Pass>& passes) {
  std::map<int, std::vector<const Pass*>> by;
  for (const auto& p : passes) by[p.size_class].push_back(&p);
  std::map<int, PassStats> out;
  for (const auto& [c, v] : by) {
    PassStats s;
    s.passes = v.size();
    std::vector<std::int64_t> ids;
    double h = 0, h2 = 0, t = 0, t2 = 0;
    for (const Pass* p : v) {
      ids.push_back(p->id);
      h += p->max_height, h2 += p->max_height * p->max_height;
      t += p->cycle(), t2 += p->cycle() * p->cycle();
    }
    std::sort(ids.begin(), ids.end());
    s.particles = static_cast<std::size_t>(std::unique(ids.begin(), ids.end()) - ids.begin());
    const double n = static_cast<double>(v.size());
    s.mean_height = h / n;
    s.mean_cycle = t / n;
    if (v.size() > 1) {
      s.sd_height = std::sqrt(std::max(0.0, (h2 - n * s.mean_height * s.mean_height) / (n - 1)));
      const double sd_t =
          std::sqrt(std::max(0.0, (t2 - n * s.mean_cycle * s.mean_cycle) / (n - 1)));
      s.se_height = s.sd_height / std::sqrt(n);
      s.se_cycle = sd_t / std::sqrt(n);
    } else {
      s.sd_height = s.se_height = s.se_cycle = kNaN;
    }
    out[c] = s;
  }
  return out;
}

AdhesionSample adhesion_of_frame(const ParticleFrame& f, const AdhesionOptions& opt) {
  require_arrays(f, {"radius", "size_class", "pan_tilt", "wall"});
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
