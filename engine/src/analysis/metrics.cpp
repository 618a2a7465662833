// metrics.cpp — the pre-impact structure (force chains, |Tr| statistics,
// coordination, filling fraction by two rules, R_g) and the quantile
// helpers; the dynamic measures are in propagation.cpp.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "analysis/analysis_util.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"

namespace rubble {

using analysis_detail::cross;
using analysis_detail::kNaN;
using analysis_detail::require_length;

namespace {

// Winding number of the point (px, py) about the outer boundary polygons of
// a tessellation (non-zero: inside).
int winding_number(const QuadronTessellation& t, double px, double py) {
  int w = 0;
  for (const Quadron& q : t.quadrons) {
    if (!q.outer) continue;
    const double s = cross(q.bx - q.ax, q.by - q.ay, px - q.ax, py - q.ay);
    if (q.ay <= py) {
      if (q.by > py && s > 0) ++w;
    } else if (q.by <= py && s < 0) {
      --w;
    }
  }
  return w;
}

// Kolmogorov-Smirnov distance between the sorted sample `tail` (all > x0)
// and the exponential CDF 1 - exp(-(x - x0)/scale).
double ks_exponential(const std::vector<double>& tail, double x0, double scale) {
  const double m = static_cast<double>(tail.size());
  double d = 0;
  for (std::size_t k = 0; k < tail.size(); ++k) {
    const double f = 1.0 - std::exp(-(tail[k] - x0) / scale);
    d = std::max(d, std::max(static_cast<double>(k + 1) / m - f, f - static_cast<double>(k) / m));
  }
  return d;
}

// Area of the convex hull of the disks (x, y, radius): each outline
// sampled at kOutline points, hull by Andrew's monotone chain. The sampled
// hull lies inside the true one and misses at most r^2/2 (theta - sin
// theta) per arc of theta = 2 pi / kOutline: ~1e-7 of an aggregate's area.
double disk_hull_area(std::span<const double> x, std::span<const double> y,
                      std::span<const double> radius) {
  constexpr int kOutline = 128;
  std::vector<std::pair<double, double>> pts;
  pts.reserve(x.size() * kOutline);
  for (std::size_t p = 0; p < x.size(); ++p) {
    for (int k = 0; k < kOutline; ++k) {
      const double a = 2 * std::numbers::pi * k / kOutline;
      pts.emplace_back(x[p] + radius[p] * std::cos(a), y[p] + radius[p] * std::sin(a));
    }
  }
  if (pts.size() < 3) return 0;
  std::sort(pts.begin(), pts.end());
  std::vector<std::pair<double, double>> hull(2 * pts.size());
  std::size_t h = 0;
  const auto turn = [](const auto& o, const auto& a, const auto& b) {
    return cross(a.first - o.first, a.second - o.second, b.first - o.first, b.second - o.second);
  };
  for (const auto& q : pts) {  // lower hull
    while (h >= 2 && turn(hull[h - 2], hull[h - 1], q) <= 0) --h;
    hull[h++] = q;
  }
  for (std::size_t i = pts.size() - 1, lower = h + 1; i-- > 0;) {  // upper hull
    while (h >= lower && turn(hull[h - 2], hull[h - 1], pts[i]) <= 0) --h;
    hull[h++] = pts[i];
  }
  double area = 0;
  for (std::size_t i = 0; i + 1 < h; ++i) {
    area += cross(hull[i].first, hull[i].second, hull[i + 1].first, hull[i + 1].second);
  }
  return 0.5 * area;
}

}  // namespace

TailFit fit_exponential_tail(std::span<const double> values, double x0) {
  TailFit fit;
  fit.x0 = x0;
  std::vector<double> tail;
  for (double v : values) {
    if (std::isfinite(v) && v > x0) tail.push_back(v);
  }
  fit.samples = static_cast<int>(tail.size());
  if (tail.empty()) return fit;
  std::sort(tail.begin(), tail.end());
  // Maximum likelihood of a shifted exponential: the mean excess over x0.
  double sum = 0;
  for (double v : tail) sum += v - x0;
  fit.scale = sum / static_cast<double>(tail.size());
  fit.ks = fit.scale > 0 ? ks_exponential(tail, x0, fit.scale) : 1.0;
  return fit;
}

double quantile(std::span<const double> values, double q, std::vector<double>& scratch) {
  scratch.clear();
  for (double v : values) {
    if (std::isfinite(v)) scratch.push_back(v);
  }
  if (scratch.empty()) return kNaN;
  std::sort(scratch.begin(), scratch.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(scratch.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, scratch.size() - 1);
  const double w = pos - static_cast<double>(lo);
  return w == 0 ? scratch[lo] : scratch[lo] + w * (scratch[hi] - scratch[lo]);
}

void top_fraction(std::span<const double> values, double fraction,
                  std::span<std::uint8_t> out_flags, std::vector<double>& scratch) {
  require_length(out_flags.size(), values.size(), "out_flags", "top_fraction");
  std::fill(out_flags.begin(), out_flags.end(), std::uint8_t{0});
  if (!(fraction > 0)) return;
  const double threshold = quantile(values, 1.0 - fraction, scratch);
  if (std::isnan(threshold)) return;
  // fraction >= 1 takes every finite value, including those at the minimum.
  const bool all = fraction >= 1;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (std::isfinite(values[k]) && (all || values[k] > threshold)) out_flags[k] = 1;
  }
}

StructureReport analyze_structure(const StructureInput& in, const StructureOptions& options) {
  const std::size_t n = in.x.size();
  const char* call = "analyze_structure";
  require_length(in.y.size(), n, "y", call);
  require_length(in.radius.size(), n, "radius", call);
  require_length(in.mass.size(), n, "mass", call);
  require_length(in.inertia.size(), n, "inertia", call);
  require_length(in.omega.size(), n, "omega", call);
  require_length(in.torque.size(), n, "torque", call);
  if (options.histogram_bins < 1) {
    throw Error("analyze_structure: histogram_bins = " + std::to_string(options.histogram_bins) +
                ": must be >= 1");
  }

  StructureReport r;
  QuadronTessellation& t = r.tessellation;
  compute_quadrons(in.x, in.y, in.radius, in.contacts, t);

  // Nondimensional stress and its trace (negative = compression).
  r.stress.resize(4 * n);
  particle_stress(StressInput{in.radius, in.inertia, in.omega, in.torque, in.contacts}, t.area,
                  nondimensional_stress_scale(in.units), r.stress);
  r.trace.resize(n);
  std::vector<double> abs_trace(n);
  for (std::size_t p = 0; p < n; ++p) {
    r.trace[p] = r.stress[4 * p] + r.stress[4 * p + 3];
    abs_trace[p] = std::abs(r.trace[p]);
  }

  // |Tr| statistics over the particles with a defined stress.
  std::vector<double> sorted;
  r.median_abs_trace = quantile(abs_trace, 0.5, sorted);
  r.stressed_particles = static_cast<int>(sorted.size());
  r.chain.resize(n);
  top_fraction(abs_trace, options.chain_fraction, r.chain, sorted);
  // top_fraction re-sorted `sorted`; it holds the finite |Tr| ascending.
  const int bins = options.histogram_bins;
  r.histogram_edges.assign(static_cast<std::size_t>(bins) + 1, 0.0);
  r.histogram_density.assign(static_cast<std::size_t>(bins), 0.0);
  if (!sorted.empty()) {
    r.max_abs_trace = sorted.back();
    r.median_over_max = r.max_abs_trace > 0 ? r.median_abs_trace / r.max_abs_trace : 0;
    int above = 0;
    for (double v : sorted) above += v > options.trace_threshold ? 1 : 0;
    r.p_trace_above = static_cast<double>(above) / static_cast<double>(sorted.size());

    // Histogram as a probability density over [0, max].
    const double width = r.max_abs_trace > 0 ? r.max_abs_trace / bins : 1.0;
    for (int b = 0; b <= bins; ++b) r.histogram_edges[b] = width * b;
    for (double v : sorted) {
      const int b = std::min(bins - 1, static_cast<int>(v / width));
      r.histogram_density[b] += 1.0;
    }
    for (double& d : r.histogram_density) d /= static_cast<double>(sorted.size()) * width;

    // Exponential tail above the median.
    r.tail = fit_exponential_tail(sorted, r.median_abs_trace);
  } else {
    r.median_abs_trace = 0;
  }

  // Coordination numbers with and without rattlers.
  int network_particles = 0, network_contacts = 0;
  for (std::size_t p = 0; p < n; ++p) network_particles += t.rattler[p] ? 0 : 1;
  for (std::uint8_t c : t.network_contact) network_contacts += c;
  r.rattlers = static_cast<int>(n) - network_particles;
  r.coordination_all =
      n > 0 ? 2.0 * static_cast<double>(in.contacts.size()) / static_cast<double>(n) : 0;
  r.coordination_no_rattlers =
      network_particles > 0 ? 2.0 * network_contacts / static_cast<double>(network_particles) : 0;
  {
    std::vector<int> degree(n, 0);
    for (std::size_t c = 0; c < t.network_contact.size(); ++c) {
      if (!t.network_contact[c]) continue;
      ++degree[static_cast<std::size_t>(in.contacts[c].i)];
      ++degree[static_cast<std::size_t>(in.contacts[c].j)];
    }
    long bulk_contacts = 0;
    for (std::size_t p = 0; p < n; ++p) {
      if (t.rattler[p] || t.boundary[p]) continue;
      ++r.bulk_particles;
      bulk_contacts += degree[p];
    }
    r.coordination_bulk =
        r.bulk_particles > 0 ? static_cast<double>(bulk_contacts) / r.bulk_particles : 0;
  }

  // Filling fraction: disk area inside the boundary polygon over its area.
  // An outer edge a -> b of p (anticlockwise around p's centre by the angle
  // delta) cuts off the circular segment r^2/2 (delta - sin delta) of p's disk.
  if (t.boundary_area > 0) {
    double disk = 0;
    for (std::size_t p = 0; p < n; ++p) {
      const double full = std::numbers::pi * in.radius[p] * in.radius[p];
      if (!t.rattler[p]) {
        disk += full;
      } else if (winding_number(t, in.x[p], in.y[p]) != 0) {
        disk += full;
      }
    }
    for (const Quadron& q : t.quadrons) {
      if (!q.outer) continue;
      const double ux = q.ax - in.x[q.particle], uy = q.ay - in.y[q.particle];
      const double vx = q.bx - in.x[q.particle], vy = q.by - in.y[q.particle];
      double delta = std::atan2(cross(ux, uy, vx, vy), ux * vx + uy * vy);
      if (delta <= 0) delta += 2 * std::numbers::pi;
      const double rp = in.radius[q.particle];
      disk -= 0.5 * rp * rp * (delta - std::sin(delta));
    }
    r.filling_fraction = disk / t.boundary_area;
  }
  {
    double disk = 0;
    for (std::size_t p = 0; p < n; ++p) disk += std::numbers::pi * in.radius[p] * in.radius[p];
    const double hull = disk_hull_area(in.x, in.y, in.radius);
    r.filling_fraction_hull = hull > 0 ? disk / hull : 0;
  }

  // Centre of mass and radius of gyration (mass weights, about the COM).
  double msum = 0, mx = 0, my = 0;
  for (std::size_t p = 0; p < n; ++p) {
    msum += in.mass[p];
    mx += in.mass[p] * in.x[p];
    my += in.mass[p] * in.y[p];
  }
  if (msum > 0) {
    r.com_x = mx / msum;
    r.com_y = my / msum;
    double i2 = 0;
    for (std::size_t p = 0; p < n; ++p) {
      const double dx = in.x[p] - r.com_x, dy = in.y[p] - r.com_y;
      i2 += in.mass[p] * (dx * dx + dy * dy);
    }
    r.radius_of_gyration = std::sqrt(i2 / msum);
  }
  return r;
}

}  // namespace rubble
