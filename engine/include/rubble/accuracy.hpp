// rubble/accuracy.hpp — error measures of an approximate run against a
// reference run of the same scene (what `rubble bench accuracy` reports).
//
//   rubble::TrajectorySample s;   // one per output time, for both runs
//   ...
//   rubble::AccuracyErrors e = rubble::compare_trajectories(ref, run, l0, e_scale);
//
// The runs are compared at equal simulated times: the samples of both runs
// must be taken at the same times (see snap_step to choose a dt that divides
// the output interval). Nothing here needs a World.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace rubble {

// RMS position error over all N particles in units of `length` (e.g. the
// mean diameter l0):  sqrt( (1/N) sum_i |r_i - r_ref,i|^2 ) / length.
// 0 for N = 0. Throws rubble::Error for spans of different lengths or
// length <= 0.
double rms_position_error(std::span<const double> x, std::span<const double> y,
                          std::span<const double> x_ref, std::span<const double> y_ref,
                          double length);

// Relative error of a 2D vector field (e.g. the velocities):
//   ||v - v_ref|| / ||v_ref||,  ||v||^2 = sum_i (vx_i^2 + vy_i^2).
// 0 when both are zero, +inf when only the reference is zero. Throws
// rubble::Error for spans of different lengths.
double relative_field_error(std::span<const double> vx, std::span<const double> vy,
                            std::span<const double> vx_ref, std::span<const double> vy_ref);

// max_k |a_k - b_k| over the entries where both are finite; NaN if there is
// none. Throws rubble::Error for spans of different lengths.
double max_abs_deviation(std::span<const double> a, std::span<const double> b);

// One output time of a run.
struct TrajectorySample {
  double time = 0;                   // simulated time since the impact (s)
  std::vector<double> x, y, vx, vy;  // (N) positions (m), velocities (m/s)
  double energy = 0;                 // total energy (J)
  double D = 0;                      // D(tau), mean propagating distance / R_g
  double eta = 0;                    // eta(tau) (NaN if not computed)
};

struct AccuracyErrors {
  double pos_rms_err = 0;      // rms_position_error at the last sample (units of length)
  double pos_rms_err_max = 0;  // ... its maximum over the samples
  double vel_rel_err = 0;      // relative_field_error of the velocities at the last sample
  double D_max_dev = 0;        // max over the samples of |D - D_ref|
  double eta_dev = 0;          // |eta - eta_ref| at the last sample
  // max over the samples of |E - E_ref| / energy_scale; the total energy is
  // dominated by the (nearly constant) gravitational binding energy, so the
  // scale is the energy the impact put in, not |E_ref|.
  double energy_rel_err = 0;
};

// Compares `run` against `ref` sample by sample. Throws rubble::Error when
// the runs have different numbers of samples or particles, no sample, or a
// pair of samples whose times differ by more than 1e-9 relative (they must
// be taken at equal simulated times), or length / energy_scale <= 0.
AccuracyErrors compare_trajectories(std::span<const TrajectorySample> ref,
                                    std::span<const TrajectorySample> run, double length,
                                    double energy_scale);

// A fixed step that divides an output interval: steps = max(1,
// round(interval / dt_wanted)), dt = interval / steps. Its relative distance
// from dt_wanted is at most 1 / (2 steps) (for steps > 1). Throws
// rubble::Error unless both are positive and finite.
struct SnappedStep {
  double dt = 0;
  std::int64_t steps = 0;  // per interval
};
SnappedStep snap_step(double dt_wanted, double interval);

// Pareto front of points to be minimised in both coordinates: flag k is 1
// when no other point has cost <= cost_k and error <= error_k with at least
// one of them strictly smaller. Points with a non-finite coordinate are
// never on the front and dominate nothing. Exact duplicates are all on the
// front. Throws rubble::Error for spans of different lengths.
std::vector<std::uint8_t> pareto_front(std::span<const double> cost, std::span<const double> error);

}  // namespace rubble
