// chain1d.cpp — the paper's 1D sphere-chain test (Sec. 4 and its
// supplemental material): how the time a velocity peak needs to travel along
// a straight chain of touching spheres scales with the impact speed, and how
// the initial embedding (pre-overlap) speeds it up.
//
// In an uncompressed Hertzian chain a strike launches a solitary wave whose
// speed grows as u^(1/5) (Nesterenko 1983), so the travel time goes as
// u^-0.2, the paper's exponent; pre-compression adds a linear (sound) part
// that makes slow strikes travel faster and the exponent shallower.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "rubble/error.hpp"
#include "rubble/reproduce/reproduce.hpp"
#include "rubble/world.hpp"

namespace rubble::reproduce {

namespace {

// Least-squares slope of y against x.
double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    sx += x[k];
    sy += y[k];
    sxx += x[k] * x[k];
    sxy += x[k] * y[k];
  }
  const double den = n * sxx - sx * sx;
  return den != 0 ? (n * sxy - sx * sy) / den : NAN;
}

// One strike: returns the travel time (s) of the peak of v_x from particle
// `from` to particle `to`, and the peak speed at `to` (m/s).
void strike(double diameter, double embedding, double speed, int n, int from, int to,
            double& out_travel, double& out_peak) {
  WorldDef def = default_world_def();
  def.capacity = n;
  const Material& mat = def.material;
  const double r = 0.5 * diameter;
  // dt: 50 steps per Hertz collision at the strike speed (the strike's
  // overlap exceeds the pre-overlap for every case run here).
  def.dt = hertz_contact_time(mat, r, r, speed) / 50;
  def.effects.gravity = GravityMode::kNone;
  def.effects.track_failures = false;
  def.threads = 1;
  World w(def);
  const double pitch = diameter * (1 - embedding);
  for (int k = 0; k < n; ++k) w.add_particle({.x = k * pitch, .y = 0, .radius = r});
  w.set_velocity(0, speed, 0);
  const StateView s = w.state();
  double max_from = 0, max_to = 0, t_from = 0, t_to = 0;
  // Stop once the peak has passed `to` (its speed back below half the
  // peak), with a cap of 200 solitary-wave crossings of the whole chain.
  const auto cap =
      static_cast<std::int64_t>(200.0 * n * hertz_contact_time(mat, r, r, speed) / def.dt);
  for (std::int64_t k = 0; k < cap; ++k) {
    w.step();
    const double vf = s.vx[static_cast<std::size_t>(from)];
    const double vt = s.vx[static_cast<std::size_t>(to)];
    if (vf > max_from) {
      max_from = vf;
      t_from = w.time();
    }
    if (vt > max_to) {
      max_to = vt;
      t_to = w.time();
    }
    if (max_to > 1e-3 * speed && vt < 0.5 * max_to) break;
  }
  out_travel = t_to - t_from;
  out_peak = max_to;
}

}  // namespace

ChainStudy chain_study(const Units& units, const std::vector<double>& u_impacts,
                       const std::vector<double>& embeddings, int particles, const Log& log) {
  const auto wall0 = std::chrono::steady_clock::now();
  ChainStudy out;
  out.units = units;
  out.diameter = units.l0;
  // Measure well away from both ends: the strike needs a few particles to
  // form its pulse, and the far free end must not send its release wave
  // back into the measured stretch before the peak has passed.
  out.particles = particles;
  out.from = particles / 8;
  out.to = particles / 2;
  out.embeddings = embeddings;
  for (double e : embeddings) {
    std::vector<double> lx, ly;
    for (double u : u_impacts) {
      ChainRun run;
      run.u_impact = u;
      run.embedding = e;
      double travel = 0, peak = 0;
      strike(out.diameter, e, u * units.v0, particles, out.from, out.to, travel, peak);
      run.travel_tau = travel / units.t0;
      run.peak_u_to = peak / (u * units.v0);
      out.runs.push_back(run);
      if (run.travel_tau > 0) {
        lx.push_back(std::log(u));
        ly.push_back(std::log(run.travel_tau));
      }
      if (log) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "  chain: embedding %.0e d, u = %g: travel %.4g t0, peak %.3f u_impact", e, u,
                      run.travel_tau, run.peak_u_to);
        log(buf);
      }
    }
    out.exponents.push_back(lx.size() >= 2 ? slope(lx, ly) : NAN);
  }
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace rubble::reproduce
