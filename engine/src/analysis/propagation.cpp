// propagation.cpp — the dynamic measures of Huang et al. Sec. 3.2-3.3 over
// the frames after an impact (PropagationAnalyzer: D, D per sector, u_w,
// eta, movers and responders on chains against chance, the reach and the
// response delay, failures, scattered particles, chain speeds vs distance)
// and the pre-impact contact flags they compare with.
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
std::uint64_t pair_key(std::int32_t i, std::int32_t j) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(i)) << 32) |
         static_cast<std::uint32_t>(j);
}
}  // namespace

PreImpactFlags::PreImpactFlags(std::span<const Contact> pre_impact) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> v;
  for (const Contact& c : pre_impact) {
    if (c.flags & (kSliding | kRolling)) v.emplace_back(pair_key(c.i, c.j), c.flags);
  }
  std::sort(v.begin(), v.end());
  for (const auto& [k, f] : v) {
    keys_.push_back(k);
    flags_.push_back(f);
  }
}

std::uint32_t PreImpactFlags::new_flags(const Contact& c) const {
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), pair_key(c.i, c.j));
  if (it == keys_.end() || *it != pair_key(c.i, c.j)) return c.flags;
  return c.flags & ~flags_[static_cast<std::size_t>(it - keys_.begin())];
}

PropagationAnalyzer::PropagationAnalyzer(const PropagationSetup& setup,
                                         const PropagationOptions& options)
    : options_(options), units_(setup.units), dt_(setup.dt) {
  const char* call = "PropagationAnalyzer";
  n_ = setup.x.size();
  require_length(setup.y.size(), n_, "y", call);
  require_length(setup.mass.size(), n_, "mass", call);
  require_length(setup.radius.size(), n_, "radius", call);
  require_length(setup.pre_trace.size(), n_, "pre_trace", call);
  if (!setup.pre_coordination.empty()) {
    require_length(setup.pre_coordination.size(), n_, "pre_coordination", call);
  }
  if (setup.impact_particle < 0 || static_cast<std::size_t>(setup.impact_particle) >= n_) {
    throw Error("PropagationAnalyzer: impact particle " + std::to_string(setup.impact_particle) +
                " out of range [0, " + std::to_string(n_) + ")");
  }
  const double dnorm = std::hypot(setup.impact_dir_x, setup.impact_dir_y);
  if (!(dnorm > 0) || !std::isfinite(dnorm)) {
    throw Error("PropagationAnalyzer: impact direction must be a finite non-zero vector");
  }
  if (!(setup.u_impact > 0)) {
    throw Error("PropagationAnalyzer: u_impact = " + std::to_string(setup.u_impact) +
                ": must be positive");
  }
  if (!(setup.dt > 0)) throw Error("PropagationAnalyzer: dt must be positive");
  if (!(units_.t0 > 0) || !(units_.v0 > 0) || !(units_.l0 > 0)) {
    throw Error("PropagationAnalyzer: units t0, v0 and l0 must be positive");
  }
  if (!(options_.bin_width > 0)) throw Error("PropagationAnalyzer: bin_width must be positive");
  if (!(options_.window_t0 > 0)) throw Error("PropagationAnalyzer: window_t0 must be positive");
  window_steps_ =
      std::max<std::int64_t>(1, std::llround(options_.window_t0 * units_.t0 / setup.dt));

  impact_x_ = setup.x[setup.impact_particle];
  impact_y_ = setup.y[setup.impact_particle];
  dir_x_ = setup.impact_dir_x / dnorm;
  dir_y_ = setup.impact_dir_y / dnorm;
  u_impact_ = setup.u_impact;
  u_th_ = options_.u_threshold > 0 ? options_.u_threshold : options_.alpha * u_impact_;
  impact_time_ = setup.impact_time;
  radius_.assign(setup.radius.begin(), setup.radius.end());

  // S1 (= the force chains): top s1_fraction of pre-impact |Tr|.
  std::vector<double> abs_trace(n_);
  for (std::size_t p = 0; p < n_; ++p) abs_trace[p] = std::abs(setup.pre_trace[p]);
  s1_.resize(n_);
  top_fraction(abs_trace, options_.s1_fraction, s1_, scratch_);
  // The same fraction ranked over all N, a particle without a stress (no
  // contact) at the bottom: the other reading of the paper's S1 (eta_all_n).
  for (double& a : abs_trace) a = std::isnan(a) ? 0.0 : a;
  s1_all_n_.resize(n_);
  top_fraction(abs_trace, options_.s1_fraction, s1_all_n_, scratch_);
  // The chance level of "a mover is a chain particle": the S1 share among
  // all particles in the mover's pre-impact distance bin.
  impact_particle_ = setup.impact_particle;
  {
    pre_distance_.assign(n_, 0.0);
    for (std::size_t p = 0; p < n_; ++p) {
      pre_distance_[p] = std::hypot(setup.x[p] - impact_x_, setup.y[p] - impact_y_);
      extent_ = std::max(extent_, pre_distance_[p]);
    }
    std::vector<double> in_bin(distance_bin_count(), 0.0), chain_in_bin(in_bin.size(), 0.0);
    for (std::size_t p = 0; p < n_; ++p) {
      in_bin[distance_bin(p)] += 1;
      chain_in_bin[distance_bin(p)] += s1_[p] ? 1 : 0;
    }
    chain_chance_.resize(n_);
    for (std::size_t p = 0; p < n_; ++p) {
      chain_chance_[p] = chain_in_bin[distance_bin(p)] / in_bin[distance_bin(p)];
    }
  }
  response_tau_.assign(n_, std::numeric_limits<double>::infinity());
  response_tau_[static_cast<std::size_t>(impact_particle_)] = std::nan("");
  pre_flags_ = PreImpactFlags(setup.pre_contacts);
  pre_coordination_.assign(n_, 0);
  for (std::size_t p = 0; p < setup.pre_coordination.size(); ++p) {
    pre_coordination_[p] = setup.pre_coordination[p];
  }

  // Pre-impact radius of gyration about the centre of mass.
  double msum = 0, mx = 0, my = 0;
  for (std::size_t p = 0; p < n_; ++p) {
    msum += setup.mass[p];
    mx += setup.mass[p] * setup.x[p];
    my += setup.mass[p] * setup.y[p];
  }
  if (!(msum > 0)) throw Error("PropagationAnalyzer: total mass must be positive");
  const double cx = mx / msum, cy = my / msum;
  double i2 = 0;
  for (std::size_t p = 0; p < n_; ++p) {
    const double dx = setup.x[p] - cx, dy = setup.y[p] - cy;
    i2 += setup.mass[p] * (dx * dx + dy * dy);
  }
  rg_ = std::sqrt(i2 / msum);
  if (!(rg_ > 0)) throw Error("PropagationAnalyzer: radius of gyration is zero");
}

double PropagationAnalyzer::distance_ceiling() const {
  double sum = 0;
  for (double d : pre_distance_) sum += d;
  return n_ > 0 ? sum / (static_cast<double>(n_) * rg_) : kNaN;
}

PropagationAnalyzer::ResponseDelay PropagationAnalyzer::response_delay() const {
  ResponseDelay r;
  const std::size_t bins = distance_bin_count();
  // Per bin and class (0 non-chain, 1 chain) the response taus, +inf for
  // those that have not responded; the impacted particle (NaN) left out.
  std::vector<std::array<std::vector<double>, 2>> taus(bins);
  for (std::size_t p = 0; p < n_; ++p) {
    if (std::isnan(response_tau_[p])) continue;
    taus[distance_bin(p)][s1_[p] ? 1 : 0].push_back(response_tau_[p]);
  }
  // The median of a class: +inf (undefined) when its middle is missing.
  auto median = [](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    const std::size_t k = v.size();
    return k % 2 == 1 ? v[k / 2] : 0.5 * (v[k / 2 - 1] + v[k / 2]);
  };
  double sum = 0, weight = 0;
  for (auto& pair : taus) {
    if (pair[0].size() < 3 || pair[1].size() < 3) continue;
    const double non_chain = median(pair[0]), chain = median(pair[1]);
    if (!std::isfinite(non_chain) || !std::isfinite(chain)) continue;
    const double w = static_cast<double>(pair[0].size() + pair[1].size());
    sum += w * (non_chain - chain);
    weight += w;
    ++r.bins;
    r.bins_chain_first += chain < non_chain ? 1 : 0;
  }
  if (weight > 0) r.delay = sum / weight;
  return r;
}

int PropagationAnalyzer::sector_of(double dx, double dy) const {
  // Coordinates in the impact frame: along the impact direction and
  // anticlockwise across it; octants by comparisons only (no trigonometry).
  const double along = dx * dir_x_ + dy * dir_y_;
  const double perp = cross(dir_x_, dir_y_, dx, dy);
  if (perp >= 0 && along > 0) return perp < along ? 0 : 1;    // [0, 90)
  if (perp > 0 && along <= 0) return perp > -along ? 2 : 3;   // [90, 180)
  if (perp <= 0 && along < 0) return -perp < -along ? 4 : 5;  // [180, 270)
  if (perp < 0 && along >= 0) return -perp > along ? 6 : 7;   // [270, 360)
  return 0;                                                   // at the impact point
}

const FrameMetrics& PropagationAnalyzer::add_frame(const PropagationFrame& frame) {
  const char* call = "PropagationAnalyzer::add_frame";
  require_length(frame.x.size(), n_, "x", call);
  require_length(frame.y.size(), n_, "y", call);
  require_length(frame.vx.size(), n_, "vx", call);
  require_length(frame.vy.size(), n_, "vy", call);
  if (!frame.stress.empty()) require_length(frame.stress.size(), 4 * n_, "stress", call);
  if (!frames_.empty() && frame.step <= frames_.back().step) {
    throw Error("PropagationAnalyzer::add_frame: step " + std::to_string(frame.step) +
                " does not follow step " + std::to_string(frames_.back().step));
  }

  FrameMetrics f;
  reached_.clear();
  f.step = frame.step;
  f.tau = (frame.time - impact_time_) / units_.t0;

  // D over all particles and per sector (sums in index order).
  double sum = 0;
  std::array<double, 8> sector_sum{};
  const double l_bin = options_.bin_width * units_.l0;
  for (std::size_t p = 0; p < n_; ++p) {
    const double u = std::hypot(frame.vx[p], frame.vy[p]) / units_.v0;
    const double dx = frame.x[p] - impact_x_, dy = frame.y[p] - impact_y_;
    const double dist = std::hypot(dx, dy);
    if (u > u_th_) {
      const int s = sector_of(dx, dy);
      sum += dist;
      sector_sum[s] += dist;
      ++f.moving;
      ++f.moving_sector[s];
      if (p != static_cast<std::size_t>(impact_particle_)) {
        ++f.moving_response;
        f.moving_chain += s1_[p] ? 1 : 0;
        f.moving_chain_chance += chain_chance_[p];
        if (std::isinf(response_tau_[p])) response_tau_[p] = f.tau;
      }
    }
    if (std::isfinite(response_tau_[p])) {
      ++f.responded_response;
      f.responded_chain += s1_[p] ? 1 : 0;
      f.responded_chain_chance += chain_chance_[p];
      reached_.push_back(pre_distance_[p]);
    }
    // Chain speeds in distance bins of bin_width * l0.
    if (s1_[p]) {
      const auto b = static_cast<std::size_t>(dist / l_bin);
      if (b >= f.chain_speed_count.size()) {
        f.chain_speed_count.resize(b + 1, 0);
        f.chain_speed_mean.resize(b + 1, 0.0);
        f.chain_speed_max.resize(b + 1, 0.0);
      }
      const double rel = u / u_impact_;
      ++f.chain_speed_count[b];
      f.chain_speed_mean[b] += rel;
      f.chain_speed_max[b] = std::max(f.chain_speed_max[b], rel);
    }
  }
  f.D = f.moving > 0 ? sum / (rg_ * f.moving) : 0;
  if (!reached_.empty() && extent_ > 0) f.reach = quantile(reached_, 0.95, scratch_) / extent_;
  for (int s = 0; s < 8; ++s) {
    f.D_sector[s] = f.moving_sector[s] > 0 ? sector_sum[s] / (rg_ * f.moving_sector[s]) : 0;
  }
  for (std::size_t b = 0; b < f.chain_speed_count.size(); ++b) {
    if (f.chain_speed_count[b] > 0) f.chain_speed_mean[b] /= f.chain_speed_count[b];
  }

  // u_w: D one window earlier, interpolated linearly in steps between frames.
  f.u_w = kNaN;
  const std::int64_t back = frame.step - window_steps_;
  if (!frames_.empty() && back >= frames_.front().step) {
    std::size_t k = frames_.size() - 1;
    while (frames_[k].step > back) --k;  // frames_[k].step <= back < next
    double d_back = frames_[k].D;
    if (frames_[k].step < back) {
      const bool has_next = k + 1 < frames_.size();
      const std::int64_t s1 = has_next ? frames_[k + 1].step : frame.step;
      const double d1 = has_next ? frames_[k + 1].D : f.D;
      const double w =
          static_cast<double>(back - frames_[k].step) / static_cast<double>(s1 - frames_[k].step);
      d_back = frames_[k].D + w * (d1 - frames_[k].D);
    }
    const double window = static_cast<double>(window_steps_) * dt_ / units_.t0;
    f.u_w = (f.D - d_back) / window;
  }

  // eta = N(S1 n S2) / N(S2), S2 = top s2_fraction of max(|s12|, |s21|).
  f.eta = f.eta_all_n = kNaN;
  if (!frame.stress.empty()) {
    shear_.resize(n_);
    s2_.resize(n_);
    for (std::size_t p = 0; p < n_; ++p) {
      const double a = std::abs(frame.stress[4 * p + 1]), b = std::abs(frame.stress[4 * p + 2]);
      shear_[p] = (std::isnan(a) || std::isnan(b)) ? kNaN : std::max(a, b);
    }
    top_fraction(shear_, options_.s2_fraction, s2_, scratch_);
    int n2 = 0, n12 = 0, n12_all = 0, n2_reached = 0, n12_reached = 0;
    for (std::size_t p = 0; p < n_; ++p) {
      n2 += s2_[p];
      n12 += (s2_[p] && s1_[p]) ? 1 : 0;
      n12_all += (s2_[p] && s1_all_n_[p]) ? 1 : 0;
      // Reached: a finite first response (the impacted particle's is NaN).
      if (s2_[p] && std::isfinite(response_tau_[p])) {
        ++n2_reached;
        n12_reached += s1_[p];
      }
    }
    f.eta_count = n2;
    f.eta_reached_count = n2_reached;
    f.eta_reached_s1 = n12_reached;
    if (n2 > 0) {
      f.eta = static_cast<double>(n12) / n2;
      f.eta_all_n = static_cast<double>(n12_all) / n2;
    }
  }

  // Failures and scattered particles from the contact list.
  if (frame.has_contacts) {
    coordination_.assign(n_, 0);
    for (std::size_t c = 0; c < frame.contacts.size(); ++c) {
      const Contact& k = frame.contacts[c];
      if (k.i < 0 || k.j < 0 || static_cast<std::size_t>(k.i) >= n_ ||
          static_cast<std::size_t>(k.j) >= n_) {
        throw Error("PropagationAnalyzer::add_frame: contact " + std::to_string(c) +
                    ": particle index out of range");
      }
      ++coordination_[k.i];
      ++coordination_[k.j];
      const std::uint32_t flags = pre_flags_.new_flags(k) & (kSliding | kRolling);
      if (flags) {
        FailureEvent ev;
        ev.i = k.i;
        ev.j = k.j;
        const double reach = radius_[k.i] - 0.5 * k.overlap;
        ev.x = frame.x[k.i] + reach * k.nx;
        ev.y = frame.y[k.i] + reach * k.ny;
        ev.flags = flags;
        ev.chain_pair = s1_[k.i] != s1_[k.j];
        f.sliding += (flags & kSliding) ? 1 : 0;
        f.rolling += (flags & kRolling) ? 1 : 0;
        f.failures_chain_pair += ev.chain_pair ? 1 : 0;
        f.failures.push_back(ev);
      }
    }
    for (std::size_t p = 0; p < n_; ++p) {
      if (coordination_[p] != 0) continue;
      ++f.zero_coordination;
      if (pre_coordination_[p] > 0) f.scattered.push_back(static_cast<std::int32_t>(p));
    }
  } else {
    f.sliding = f.rolling = f.failures_chain_pair = f.zero_coordination = -1;
  }

  frames_.push_back(std::move(f));
  return frames_.back();
}

}  // namespace rubble
