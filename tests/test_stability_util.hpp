// test_stability_util.hpp — invariants shared by the stability tests: finite
// state, overlap relative to r_eff, momentum, and an energy watch.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "rubble/record.hpp"
#include "rubble/world.hpp"

namespace rubble::stability {

inline const std::string kShippedAggregate =
    RUBBLE_SOURCE_DIR "/scenarios/aggregates/bidisperse_500.h5";

// Every number of the state and of every contact is finite. Returns false
// (and reports the first offender) otherwise.
inline bool all_finite(const World& w, const std::string& where) {
  const StateView s = w.state();
  for (std::size_t k = 0; k < s.size(); ++k) {
    for (double v : {s.x[k], s.y[k], s.vx[k], s.vy[k], s.angle[k], s.omega[k], s.fx[k], s.fy[k],
                     s.torque[k]}) {
      if (!std::isfinite(v)) {
        ADD_FAILURE() << where << ": particle " << k << " has a non-finite value at step "
                      << w.step_count();
        return false;
      }
    }
  }
  for (const Contact& c : w.contacts()) {
    for (double v : {c.nx, c.ny, c.overlap, c.fn, c.ft, c.mr, c.delta_s, c.delta_r}) {
      if (!std::isfinite(v)) {
        ADD_FAILURE() << where << ": contact (" << c.i << ", " << c.j
                      << ") has a non-finite value at step " << w.step_count();
        return false;
      }
    }
  }
  return true;
}

// Largest overlap / r_eff over the current contacts.
inline double max_overlap_over_reff(const World& w) {
  const StateView s = w.state();
  double worst = 0;
  for (const Contact& c : w.contacts()) {
    const double ri = s.radius[static_cast<std::size_t>(c.i)];
    const double rj = s.radius[static_cast<std::size_t>(c.j)];
    worst = std::max(worst, c.overlap * (ri + rj) / (ri * rj));
  }
  return worst;
}

struct Momentum {
  double px = 0, py = 0;  // kg m/s
  double scale = 0;       // sum_i m_i |v_i| (kg m/s): what rounding is relative to
};

inline Momentum momentum(const World& w) {
  const StateView s = w.state();
  Momentum m;
  for (std::size_t k = 0; k < s.size(); ++k) {
    m.px += s.mass[k] * s.vx[k];
    m.py += s.mass[k] * s.vy[k];
    m.scale += s.mass[k] * std::hypot(s.vx[k], s.vy[k]);
  }
  return m;
}

inline double momentum_change(const Momentum& a, const Momentum& b) {
  return std::hypot(b.px - a.px, b.py - a.py);
}

// Total energy relative to a reference: the largest excess above it and the
// last value.
struct EnergyWatch {
  double reference = 0;
  double max_excess = -INFINITY;
  double last = 0;
  explicit EnergyWatch(double e0) : reference(e0) {}
  void sample(const World& w) {
    last = w.energies().total();
    max_excess = std::max(max_excess, last - reference);
  }
};

}  // namespace rubble::stability
