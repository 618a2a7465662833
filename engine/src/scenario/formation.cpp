// formation.cpp — aggregates by gravitational collapse (paper Sec. 3.1).
//
// Phases, each run until static (KE < ke_threshold * |U_initial| and the
// contact network unchanged for stable_steps):
//   1. collapse: nucleus + annulus fall together under self-gravity with
//      viscous drag, at a softened modulus E*soft_modulus_factor so that dt
//      can be larger (the Hertz time grows as E^(-2/5));
//   2. stiffen: the modulus raised to its true value in steps of sqrt(10),
//      each stage run until its released elastic energy has been damped
//      (KE < 10 ke_threshold, checked every 10 collision times); then relax
//      at the true modulus and dt until static;
//   3. boulders (if any): released at rest one aggregate diameter above the
//      surface, settled the same way;
//   4. quench: velocities zeroed, then half a rattler roll-off time without
//      drag; if the kinetic energy crosses the threshold the packing is
//      relaxed again (up to three rounds); velocities zeroed again: the
//      aggregate is shipped at rest.
// Speed-ups change only how fast the packing is reached; the final packing
// is always relaxed with the true parameters.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "rubble/aggregate.hpp"
#include "rubble/error.hpp"
#include "rubble/units.hpp"

namespace rubble {

namespace {

constexpr double kPi = std::numbers::pi;

// The load-bearing contact network: the sorted (i, j) list of contacts
// between particles that both have >= 2 contacts. Rattlers resting on a single
// neighbour flicker in and out of touch for a long time without changing the
// packing, so they are left out of "the network did not change".
void load_bearing(std::span<const Contact> contacts, std::vector<int>& degree,
                  std::vector<std::pair<int, int>>& out) {
  std::fill(degree.begin(), degree.end(), 0);
  for (const Contact& c : contacts) {
    ++degree[static_cast<std::size_t>(c.i)];
    ++degree[static_cast<std::size_t>(c.j)];
  }
  out.clear();
  for (const Contact& c : contacts) {
    if (degree[static_cast<std::size_t>(c.i)] >= 2 && degree[static_cast<std::size_t>(c.j)] >= 2) {
      out.emplace_back(c.i, c.j);
    }
  }
}

// Contacts opened plus contacts closed between two sorted networks.
std::size_t network_changes(const std::vector<std::pair<int, int>>& a,
                            const std::vector<std::pair<int, int>>& b) {
  std::size_t ia = 0, ib = 0, changes = 0;
  while (ia < a.size() && ib < b.size()) {
    if (a[ia] == b[ib]) {
      ++ia;
      ++ib;
    } else if (a[ia] < b[ib]) {
      ++ia;
      ++changes;
    } else {
      ++ib;
      ++changes;
    }
  }
  return changes + (a.size() - ia) + (b.size() - ib);
}

// The packing's outer radius about its centre of mass c: the farthest
// particle edge.
double outer_radius(const StateView& s, Point2 c) {
  double r = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    r = std::max(r, std::hypot(s.x[k] - c.x, s.y[k] - c.y) + s.radius[k]);
  }
  return r;
}

// sqrt(d_max / g_s), g_s = G M / R^2 at the packing's outer radius R: the
// time a perched particle takes to roll off its support.
double rattler_time(const World& w) {
  const StateView s = w.state();
  double m = 0, d_max = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    m += s.mass[k];
    d_max = std::max(d_max, 2 * s.radius[k]);
  }
  const double r = outer_radius(s, centre_of_mass(s));
  const double g_s = w.def().gravitational_constant * m / (r * r);
  return std::sqrt(d_max / g_s);
}

// Sets every linear and angular velocity to zero.
void quench(World& w) {
  for (int k = 0; k < w.size(); ++k) {
    w.set_velocity(k, 0, 0);
    w.set_angular_velocity(k, 0);
  }
}

// Reports a phase's progress (a no-op without a callback).
void report_progress(const std::function<void(const FormationStatus&)>& progress,
                     const std::string& phase, std::int64_t step, double time, double ke_ratio,
                     const World& w) {
  if (!progress) return;
  FormationStatus st;
  st.phase = phase;
  st.step = step;
  st.time = time;
  st.ke_ratio = ke_ratio;
  st.contacts = static_cast<int>(w.contacts().size());
  progress(st);
}

// Places disks of the given diameters without overlap, uniformly in the
// annulus r_in <= |x| <= r_out (largest first, so they fit), using a cell
// list for the overlap test. Grows r_out by 2% after many failures.
void place_in_annulus(std::vector<double>& px, std::vector<double>& py,
                      const std::vector<double>& diam, std::size_t first, double r_in, double r_out,
                      Random& rng) {
  const double cell = *std::max_element(diam.begin(), diam.end());
  std::vector<std::size_t> order(diam.size() - first);
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = first + k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return diam[a] > diam[b]; });
  // Cell list over [-R, R]^2, rebuilt when r_out grows.
  std::vector<std::vector<std::size_t>> grid;
  int side = 0;
  double half = 0;
  std::size_t placed = 0;
  auto insert = [&](std::size_t id) {
    const int gx = static_cast<int>((px[id] + half) / cell);
    const int gy = static_cast<int>((py[id] + half) / cell);
    grid[static_cast<std::size_t>(gy * side + gx)].push_back(id);
  };
  auto regrid = [&] {
    half = r_out + cell;
    side = static_cast<int>(std::ceil(2 * half / cell)) + 1;
    grid.assign(static_cast<std::size_t>(side) * static_cast<std::size_t>(side), {});
    for (std::size_t k = 0; k < first; ++k) insert(k);
    for (std::size_t q = 0; q < placed; ++q) insert(order[q]);
  };
  regrid();
  for (std::size_t id : order) {
    const double r = 0.5 * diam[id];
    int failures = 0;
    while (true) {
      const double rad = std::sqrt(r_in * r_in + rng.uniform() * (r_out * r_out - r_in * r_in));
      const double ang = 2 * kPi * rng.uniform();
      const double x = rad * std::cos(ang), y = rad * std::sin(ang);
      const int gx = static_cast<int>((x + half) / cell), gy = static_cast<int>((y + half) / cell);
      bool free = true;
      for (int yy = std::max(gy - 1, 0); yy <= std::min(gy + 1, side - 1) && free; ++yy) {
        for (int xx = std::max(gx - 1, 0); xx <= std::min(gx + 1, side - 1) && free; ++xx) {
          for (std::size_t o : grid[static_cast<std::size_t>(yy * side + xx)]) {
            const double s = r + 0.5 * diam[o];
            if ((px[o] - x) * (px[o] - x) + (py[o] - y) * (py[o] - y) < s * s) {
              free = false;
              break;
            }
          }
        }
      }
      if (free) {
        px[id] = x;
        py[id] = y;
        insert(id);
        ++placed;
        break;
      }
      if (++failures > 2000) {
        r_out *= 1.02;
        failures = 0;
        regrid();
      }
    }
  }
}

struct PhaseLimits {
  double ke_threshold;
  int stable_steps;
  double max_time;
  double min_time = 0;  // the collapse starts at rest: it is not static before it has fallen
  double network_tolerance = 0;  // fraction of contacts that may change per step
};

// Steps until static; returns the steps taken.
std::int64_t settle(World& w, const std::string& phase, double u0, const PhaseLimits& lim,
                    const std::function<void(const FormationStatus&)>& progress,
                    FormationReport& report) {
  std::vector<int> degree(static_cast<std::size_t>(w.size()));
  std::vector<std::pair<int, int>> net, now;
  load_bearing(w.contacts(), degree, net);
  std::int64_t stable = 0, steps = 0;
  const double t_start = w.time();
  FormationStatus st;
  st.phase = phase;
  while (true) {
    w.step();
    ++steps;
    // "Unchanged": at most network_tolerance of the contacts opened or
    // closed this step (0: none at all).
    load_bearing(w.contacts(), degree, now);
    const double allowed = lim.network_tolerance * static_cast<double>(now.size());
    stable = static_cast<double>(network_changes(net, now)) <= allowed ? stable + 1 : 0;
    std::swap(net, now);
    // KE is cheap (O(N)); checking it every 10 steps is plenty.
    if (steps % 10 == 0 || stable >= lim.stable_steps) {
      const double ratio = w.kinetic_energy() / u0;
      st.step = steps;
      st.time = w.time() - t_start;
      st.ke_ratio = ratio;
      st.stable_for = stable;
      st.contacts = static_cast<int>(w.contacts().size());
      if (progress && steps % 200 == 0) progress(st);
      if (ratio < lim.ke_threshold && stable >= lim.stable_steps &&
          w.time() - t_start >= lim.min_time) {
        break;
      }
      if (w.time() - t_start > lim.max_time) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "%s: stopped at the time limit %.3g s (KE/|U0| = %.2e, network stable for "
                      "%lld steps)",
                      phase.c_str(), lim.max_time, ratio, static_cast<long long>(stable));
        report.log.push_back(buf);
        report.reached_static = false;
        return steps;
      }
    }
  }
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "%s: static after %lld steps (%.4g s simulated), KE/|U0| = %.2e, %d contacts",
                phase.c_str(), static_cast<long long>(steps), w.time() - t_start, st.ke_ratio,
                st.contacts);
  report.log.push_back(buf);
  report.final_ke_ratio = st.ke_ratio;
  return steps;
}

// Final relaxation at the true modulus and dt, in two parts.
//  - Vibrations: drag 300/t_ff damps what the stiffening left in ~t_ff/600,
//    while its terminal speed g/c stays far above what gravity needs to
//    close the small gaps the stiffening opened (they close in
//    ~sqrt(2 gap / g) ~ 0.01 t_ff): static, and at least 0.02 t_ff. (10/t_ff
//    alone left N = 3000 at KE/|U0| ~ 1e-5 at the time cap.)
//  - Rattlers: particles with 0-1 contacts still fall through their pores
//    or roll off a perch; the KE and network criteria cannot see one such
//    particle, and under the strong drag it creeps at g/c for far longer
//    than any cap. Its time scale is t_r = sqrt(d_max / g_s) in the
//    surface gravity g_s (it does not shrink with N as t_ff does): drag
//    10/t_ff (terminal speed 30x higher) for at least t_r/2, so that they
//    land; without it, a quenched packing regained KE = 1e-6 |U0| in ~80 s
//    from free-falling rattlers alone. The network criterion is not applied
//    here (a landing rattler changes the network by design); the drag-free
//    check that follows decides whether they have landed. Both parts are
//    capped at the larger of 0.1 t_ff and 3 t_r.
// The step resolves collisions at the velocity unit v0 = sqrt(G M / l0)
// (paper Sec. 2) instead of the infall speed: nothing moves faster once the
// packing has formed (a rattler landing from a pore reaches ~v0), and the
// Hertz time grows as v^(-1/5), so the step is (v_fall / v0)^(1/5) ~ 1.8x
// longer for N = 3000; the per-contact stability check still guards it.
void relax_true(World& w, const std::string& phase, const Material& mat, const FormationSpec& f,
                double drag, double t_ff, double d_min, double v_fall, double u0,
                const PhaseLimits& lim, const std::function<void(const FormationStatus&)>& progress,
                FormationReport& report, bool vibrations = true) {
  w.set_material(mat);
  const StateView s = w.state();
  const double v0 = compute_units(s.x, s.y, s.radius, s.mass, w.def().gravitational_constant).v0;
  w.set_dt(propose_dt(mat, 0.5 * d_min, std::min(v_fall, v0), f.steps_per_collision));
  const double t_r = rattler_time(w);
  PhaseLimits relax = lim;
  relax.max_time = std::min(lim.max_time, std::max(0.1 * t_ff, 3 * t_r));
  Effects e = w.def().effects;
  if (vibrations) {
    e.viscous_damping = 300 * drag;
    w.set_effects(e);
    relax.min_time = 0.02 * t_ff;
    report.steps += settle(w, phase, u0, relax, progress, report);
  }
  if (!f.settle_rattlers) return;
  e.viscous_damping = 10 * drag;
  w.set_effects(e);
  relax.min_time = 0.5 * t_r;
  relax.stable_steps = 1;
  report.steps += settle(w, phase + " (rattlers)", u0, relax, progress, report);
}

// Runs the collapse at the soft modulus, the stiffening and the final
// relaxation at the true modulus (phases 1-2 above).
void collapse_and_stiffen(World& w, const std::string& prefix, const Material& soft,
                          const Material& collapse, const Material& mat, const FormationSpec& f,
                          double drag, double t_ff, double d_min, double v_fall, double u0,
                          const PhaseLimits& lim,
                          const std::function<void(const FormationStatus&)>& progress,
                          FormationReport& report) {
  w.set_material(soft);
  w.set_dt(propose_dt(soft, 0.5 * d_min, v_fall, f.steps_per_collision));
  Effects e0 = w.def().effects;
  e0.viscous_damping = drag;
  w.set_effects(e0);
  // Collapse at the soft modulus until the infall is over: KE a hundred
  // times above the final threshold is enough, the stiffening below settles
  // the rest.
  if (f.soft_modulus_factor < 1) {
    PhaseLimits coarse = lim;
    coarse.ke_threshold = 100 * lim.ke_threshold;
    coarse.stable_steps = std::max(1, lim.stable_steps / 10);
    coarse.min_time = t_ff;
    report.steps += settle(w, prefix + "collapse (soft)", u0, coarse, progress, report);
  }
  // Stiffen to the true modulus in steps of sqrt(10): a jump straight from
  // the soft modulus would release k times the stored elastic energy at once
  // (k = 1/soft_modulus_factor) and blow the packing apart. Each stage must
  // let the packing expand to the new, smaller equilibrium overlaps
  // (delta ~ E^(-2/3)); that takes many collision times in a large aggregate
  // (the slow mode is the whole packing's breathing, not one contact), so a
  // stage runs in chunks of 10 collision times until its kinetic energy is
  // below 10 ke_threshold and falling. A fixed 40 collision times left the
  // overlaps of N = 3000 ~100x too large; the relaxation then unjammed the
  // packing (contacts 3700 -> 800). The drag of 1/20 per collision time
  // damps the released vibrations; the step follows each stage's Hertz time.
  double factor = f.soft_modulus_factor;
  int stage = 0;
  while (factor < 1) {
    factor = std::min(1.0, factor * std::sqrt(10.0));
    Material m = collapse;
    m.youngs_modulus *= factor;
    w.set_material(m);
    const double dt = propose_dt(m, 0.5 * d_min, v_fall, f.steps_per_collision);
    w.set_dt(dt);
    Effects e = w.def().effects;
    e.viscous_damping = std::max(drag, 0.05 / (dt * f.steps_per_collision));
    w.set_effects(e);
    const int chunk = static_cast<int>(10 * f.steps_per_collision);
    const int max_chunks = 400;
    int chunks = 0;
    double ke = w.kinetic_energy() / u0, previous = ke;
    do {
      previous = ke;
      w.step(chunk);
      ke = w.kinetic_energy() / u0;
      ++chunks;
    } while (!(ke < 10 * lim.ke_threshold && ke < previous) && chunks < max_chunks);
    report.steps += static_cast<std::int64_t>(chunks) * chunk;
    char buf[200];
    std::snprintf(buf, sizeof buf, "%sstiffen %d: E x %.3g, %d steps, KE/|U0| = %.2e%s",
                  prefix.c_str(), ++stage, factor, chunks * chunk, ke,
                  chunks == max_chunks ? " (stage cap reached)" : "");
    report.log.push_back(buf);
    report_progress(progress, prefix + "stiffen", report.steps, w.time(), ke, w);
  }
  // The stiffening shrinks every overlap (delta ~ E^(-2/3)), which opens
  // small gaps all through the packing; the relaxation closes them as the
  // packing settles. With the collapse's own friction and rolling
  // resistance it settles into the better-connected network they allow (a
  // relaxation at the full rolling resistance jams with the gaps open: Z
  // 2.84 instead of 3.13 for N = 3000, beta 0 in the collapse, same
  // filling); the material's values are restored afterwards, which can only
  // hold the packing more firmly.
  Material first = collapse;
  if (f.relax_shape_beta >= 0) first.shape_beta = f.relax_shape_beta;
  const bool own_collapse = first.friction != mat.friction || first.shape_beta != mat.shape_beta;
  const std::string relax = prefix + (f.soft_modulus_factor < 1 ? "relax" : "collapse");
  if (own_collapse) {
    FormationSpec held = f;
    held.settle_rattlers = false;
    relax_true(w, relax + " (collapse contacts)", first, held, drag, t_ff, d_min, v_fall, u0, lim,
               progress, report);
  }
  relax_true(w, relax, mat, f, drag, t_ff, d_min, v_fall, u0, lim, progress, report);
}

}  // namespace

World form_aggregate(const Scenario& sc, int threads, FormationReport& report,
                     const std::function<void(const FormationStatus&)>& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  const FormationSpec& f = sc.formation;
  const Material& mat = sc.material;
  Random rng(sc.seed * 0x2545f4914f6cdd1dull + 17);
  std::vector<double> diam = generate_diameters(sc.particles, mat, sc.seed);
  const std::size_t n = diam.size();
  if (n < static_cast<std::size_t>(f.nucleus) + 4) throw Error("formation: too few particles");

  // Nucleus: the first `nucleus` particles, of the largest diameter, on a
  // ring of touching disks at the origin (4 -> a 2x2 square).
  const double d_max = *std::max_element(diam.begin(), diam.end());
  const double d_min = *std::min_element(diam.begin(), diam.end());
  const double dn = f.nucleus_diameter > 0 ? f.nucleus_diameter : d_max;
  std::vector<double> px(n, 0), py(n, 0);
  const int nn = f.nucleus;
  if (nn > 0) {
    // Move nucleus-sized particles to the front (keeping the seeded order).
    std::stable_partition(diam.begin(), diam.end(), [dn](double d) { return d == dn; });
    const double ring = nn == 1 ? 0 : 0.5 * dn / std::sin(kPi / nn);
    for (int k = 0; k < nn; ++k) {
      diam[static_cast<std::size_t>(k)] = dn;
      px[static_cast<std::size_t>(k)] = ring * std::cos(2 * kPi * (k + 0.5) / nn);
      py[static_cast<std::size_t>(k)] = ring * std::sin(2 * kPi * (k + 0.5) / nn);
    }
  }
  double area = 0, mass = 0;
  for (double d : diam) {
    area += kPi * 0.25 * d * d;
    mass += sphere_mass(mat, 0.5 * d);
  }
  const double r_in = f.annulus_inner > 0 ? f.annulus_inner : 3 * dn;
  const double r_out = std::sqrt(r_in * r_in + area / (kPi * f.initial_fill));
  place_in_annulus(px, py, diam, static_cast<std::size_t>(nn), r_in, r_out, rng);

  // Collapse time scale and infall speed of the outer edge.
  const double G = kGravitationalConstant;
  const double t_ff = std::sqrt(r_out * r_out * r_out / (G * mass));
  const double v_fall = std::sqrt(2 * G * mass * (1 / r_in - 1 / r_out));
  const double drag = f.viscous_damping > 0 ? f.viscous_damping : f.viscous_damping_t_ff / t_ff;

  // The collapse and the stiffening may run with their own friction and
  // rolling resistance (see FormationSpec); the final relaxation restores
  // the material's.
  Material collapse = mat;
  if (f.collapse_friction >= 0) collapse.friction = f.collapse_friction;
  if (f.collapse_shape_beta >= 0) collapse.shape_beta = f.collapse_shape_beta;
  Material soft = collapse;
  soft.youngs_modulus *= f.soft_modulus_factor;
  WorldDef def = default_world_def();
  def.capacity = static_cast<int>(n + sc.particles.boulders.size());
  def.material = soft;
  def.threads = threads;
  def.effects = sc.effects;
  def.effects.gravity = GravityMode::kSelf;
  def.effects.viscous_damping = drag;
  def.dt = propose_dt(soft, 0.5 * d_min, v_fall, f.steps_per_collision);
  World w(def);
  for (std::size_t k = 0; k < n; ++k) {
    w.add_particle({.x = px[k], .y = py[k], .radius = 0.5 * diam[k]});
  }
  const double u0 = std::fabs(w.energies().gravitational);
  report.initial_potential = u0;
  const double max_time = f.max_time > 0 ? f.max_time : 200 * t_ff;
  PhaseLimits lim{f.ke_threshold, f.stable_steps, max_time};
  lim.network_tolerance = f.network_tolerance;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "setup: %zu particles, annulus %.1f..%.1f m, t_ff = %.4g s, drag %.3g 1/s, "
                "U0 = %.4g J",
                n, r_in, r_out, t_ff, drag, -u0);
  report.log.push_back(buf);

  collapse_and_stiffen(w, "", soft, collapse, mat, f, drag, t_ff, d_min, v_fall, u0, lim, progress,
                       report);

  if (!sc.particles.boulders.empty()) {
    // Release boulders at rest one aggregate diameter above the surface,
    // spread over the upper half at fixed polar angles.
    const StateView s = w.state();
    const auto [cx, cy] = centre_of_mass(s);
    const double rmax = outer_radius(s, {cx, cy});
    const std::size_t nb = sc.particles.boulders.size();
    for (std::size_t b = 0; b < nb; ++b) {
      const double ang =
          kPi * (0.25 + 0.5 * static_cast<double>(b) / std::max(1.0, static_cast<double>(nb) - 1));
      const double rb = 0.5 * sc.particles.boulders[b];
      const double dist = 2 * rmax + rb;
      w.add_particle(
          {.x = cx + dist * std::cos(ang), .y = cy + dist * std::sin(ang), .radius = rb});
    }
    collapse_and_stiffen(w, "boulders: ", soft, collapse, mat, f, drag, t_ff, d_min, v_fall, u0,
                         lim, progress, report);
  }

  // Quench and check: from rest and without drag, the packing must stay
  // static. Run it for stable_steps from zero velocities and report the
  // kinetic energy it regains (rattlers keep rattling in their cages, so the
  // network criterion is not applied here; the stability suite checks that
  // the aggregate does not creep over much longer runs). The aggregate is
  // then shipped at rest, so an impact starts from a quiet packing: the
  // residual speeds (~u_th otherwise) would count as "moving" in D(tau).
  double ke_before = w.kinetic_energy() / u0;
  for (int round = 1;; ++round) {
    Effects final_effects = sc.effects;
    final_effects.viscous_damping = 0;
    w.set_effects(final_effects);
    quench(w);
    // Long enough for a marginal group to show itself: half the rattler
    // roll-off time (a group at the rolling cap, invisible to the
    // criteria while it creeps under drag, collapses within ~one of
    // them); the largest KE over the check decides, not the last.
    const std::int64_t check =
        f.settle_rattlers
            ? std::max<std::int64_t>(f.stable_steps,
                                     static_cast<std::int64_t>(0.5 * rattler_time(w) / w.dt()))
            : f.stable_steps;
    double ke_max = 0;
    std::int64_t done = 0;
    while (done < check) {
      const int chunk = static_cast<int>(std::min<std::int64_t>(500, check - done));
      w.step(chunk);
      done += chunk;
      ke_max = std::max(ke_max, w.kinetic_energy() / u0);
      if (done % 20000 < 500) {
        report_progress(progress, "check without drag", done, static_cast<double>(done) * w.dt(),
                        w.kinetic_energy() / u0, w);
      }
      if (ke_max >= f.ke_threshold) break;
    }
    report.steps += done;
    report.final_ke_ratio = ke_max;
    std::snprintf(buf, sizeof buf,
                  "quench %d: KE/|U0| %.2e -> 0, then without drag for %lld steps (%.4g s): "
                  "max KE/|U0| %.2e",
                  round, ke_before, static_cast<long long>(done),
                  static_cast<double>(done) * w.dt(), ke_max);
    report.log.push_back(buf);
    if (ke_max < f.ke_threshold) break;
    if (round == 3) {
      report.reached_static = false;
      break;
    }
    // Not static after all (a marginal group set off): relax again.
    relax_true(w, "relax again", mat, f, drag, t_ff, d_min, v_fall, u0, lim, progress, report,
               false);
    ke_before = w.kinetic_energy() / u0;
  }
  quench(w);
  report.log.push_back(report.reached_static ? "shipped at rest: static"
                                             : "shipped at rest: NOT static (see above)");
  report.sim_time = w.time();
  report.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // The particles were placed at random: number them in space, so that
  // every later run's parallel loops find neighbours in nearby ids.
  return renumber_particles(w, spatial_order(w.state()));
}

}  // namespace rubble
