// accuracy.cpp — error measures against a reference run (rubble/accuracy.hpp).
#include "rubble/accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "rubble/error.hpp"

namespace rubble {

namespace {

void require_same(const char* call, std::size_t a, std::size_t b) {
  if (a != b) {
    throw Error(std::string(call) + ": spans of different lengths (" + std::to_string(a) + " and " +
                std::to_string(b) + ")");
  }
}

}  // namespace

double rms_position_error(std::span<const double> x, std::span<const double> y,
                          std::span<const double> x_ref, std::span<const double> y_ref,
                          double length) {
  const char* call = "rms_position_error";
  require_same(call, x.size(), y.size());
  require_same(call, x.size(), x_ref.size());
  require_same(call, x.size(), y_ref.size());
  if (!(length > 0)) throw Error(std::string(call) + ": length must be positive");
  if (x.empty()) return 0.0;
  // Summed in index order: deterministic.
  double sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - x_ref[i], dy = y[i] - y_ref[i];
    sum += dx * dx + dy * dy;
  }
  return std::sqrt(sum / static_cast<double>(x.size())) / length;
}

double relative_field_error(std::span<const double> vx, std::span<const double> vy,
                            std::span<const double> vx_ref, std::span<const double> vy_ref) {
  const char* call = "relative_field_error";
  require_same(call, vx.size(), vy.size());
  require_same(call, vx.size(), vx_ref.size());
  require_same(call, vx.size(), vy_ref.size());
  double diff = 0, norm = 0;
  for (std::size_t i = 0; i < vx.size(); ++i) {
    const double dx = vx[i] - vx_ref[i], dy = vy[i] - vy_ref[i];
    diff += dx * dx + dy * dy;
    norm += vx_ref[i] * vx_ref[i] + vy_ref[i] * vy_ref[i];
  }
  if (norm == 0) return diff == 0 ? 0.0 : std::numeric_limits<double>::infinity();
  return std::sqrt(diff / norm);
}

double max_abs_deviation(std::span<const double> a, std::span<const double> b) {
  require_same("max_abs_deviation", a.size(), b.size());
  double best = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!std::isfinite(a[k]) || !std::isfinite(b[k])) continue;
    const double d = std::abs(a[k] - b[k]);
    best = std::isnan(best) ? d : std::max(best, d);
  }
  return best;
}

AccuracyErrors compare_trajectories(std::span<const TrajectorySample> ref,
                                    std::span<const TrajectorySample> run, double length,
                                    double energy_scale) {
  const char* call = "compare_trajectories";
  if (ref.empty()) throw Error(std::string(call) + ": no samples");
  if (ref.size() != run.size()) {
    throw Error(std::string(call) + ": the reference has " + std::to_string(ref.size()) +
                " samples, the run " + std::to_string(run.size()));
  }
  if (!(length > 0)) throw Error(std::string(call) + ": length must be positive");
  if (!(energy_scale > 0)) throw Error(std::string(call) + ": energy_scale must be positive");
  AccuracyErrors e;
  std::vector<double> d_ref(ref.size()), d_run(ref.size());
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const TrajectorySample& a = run[k];
    const TrajectorySample& r = ref[k];
    // Equal simulated times, up to the rounding of summed steps.
    const double scale = std::max({std::abs(a.time), std::abs(r.time), 1e-300});
    if (std::abs(a.time - r.time) > 1e-9 * scale) {
      throw Error(std::string(call) + ": sample " + std::to_string(k) + " is at t = " +
                  std::to_string(a.time) + " s, the reference's at t = " + std::to_string(r.time) +
                  " s (compare at equal simulated times)");
    }
    if (a.x.size() != r.x.size()) {
      throw Error(std::string(call) + ": sample " + std::to_string(k) + " has " +
                  std::to_string(a.x.size()) + " particles, the reference " +
                  std::to_string(r.x.size()));
    }
    const double p = rms_position_error(a.x, a.y, r.x, r.y, length);
    e.pos_rms_err_max = std::max(e.pos_rms_err_max, p);
    e.energy_rel_err = std::max(e.energy_rel_err, std::abs(a.energy - r.energy) / energy_scale);
    d_ref[k] = r.D;
    d_run[k] = a.D;
    if (k + 1 == ref.size()) {
      e.pos_rms_err = p;
      e.vel_rel_err = relative_field_error(a.vx, a.vy, r.vx, r.vy);
      e.eta_dev = std::abs(a.eta - r.eta);
    }
  }
  e.D_max_dev = max_abs_deviation(d_run, d_ref);
  return e;
}

SnappedStep snap_step(double dt_wanted, double interval) {
  if (!(dt_wanted > 0) || !(interval > 0) || !std::isfinite(dt_wanted) ||
      !std::isfinite(interval)) {
    throw Error("snap_step: dt = " + std::to_string(dt_wanted) +
                " s and interval = " + std::to_string(interval) + " s must be positive and finite");
  }
  SnappedStep s;
  s.steps = std::max<std::int64_t>(1, std::llround(interval / dt_wanted));
  s.dt = interval / static_cast<double>(s.steps);
  return s;
}

std::vector<std::uint8_t> pareto_front(std::span<const double> cost,
                                       std::span<const double> error) {
  require_same("pareto_front", cost.size(), error.size());
  const std::size_t n = cost.size();
  std::vector<std::uint8_t> front(n, 0);
  // O(n^2): sweeps have tens of points.
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(cost[k]) || !std::isfinite(error[k])) continue;
    bool dominated = false;
    for (std::size_t j = 0; j < n && !dominated; ++j) {
      if (j == k || !std::isfinite(cost[j]) || !std::isfinite(error[j])) continue;
      dominated =
          cost[j] <= cost[k] && error[j] <= error[k] && (cost[j] < cost[k] || error[j] < error[k]);
    }
    front[k] = dominated ? 0 : 1;
  }
  return front;
}

}  // namespace rubble
