// world.cpp — rubble::World: creation, particles, and the fixed step.
//
// step() is velocity Verlet (kick-drift-kick) for translation and rotation:
//   kick   v += dt/2 F/m,  omega += dt/2 T/J      (forces of the last evaluation)
//   drift  x += dt v,      angle += dt omega
//   broadphase, contacts, gravity, external      (forces at the new positions,
//                                                  dashpots with half-step velocities)
//   kick   v += dt/2 F/m,  omega += dt/2 T/J
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "contact_kernel.hpp"
#include "rubble/error.hpp"
#include "world_impl.hpp"

namespace rubble {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void validate_effects(const Effects& e) {
  if (e.gravity_every < 1) {
    throw Error("effects.gravity_every = " + std::to_string(e.gravity_every) + ": must be >= 1");
  }
  if (!(e.tree_theta > 0 && e.tree_theta <= 2)) {
    throw Error("effects.tree_theta = " + std::to_string(e.tree_theta) + ": must be in (0, 2]");
  }
  if (!(std::isfinite(e.viscous_damping) && e.viscous_damping >= 0)) {
    throw Error("effects.viscous_damping = " + std::to_string(e.viscous_damping) +
                ": must be >= 0 (1/s)");
  }
  if (!std::isfinite(e.uniform_gravity[0]) || !std::isfinite(e.uniform_gravity[1])) {
    throw Error("effects.uniform_gravity: must be finite");
  }
}

ContactParams make_contact_params(const Material& m) {
  ContactParams cp;
  cp.e_star = effective_youngs(m);
  cp.g_star = effective_shear(m);
  cp.friction = m.friction;
  cp.beta = m.shape_beta;
  cp.damp_n = hertz_damping_constant(m.restitution_n);
  cp.damp_s = hertz_damping_constant(m.restitution_s);
  return cp;
}

}  // namespace

WorldDef default_world_def() {
  return WorldDef{};
}

World::World(const WorldDef& def) : impl_(std::make_unique<Impl>()) {
  if (def.capacity <= 0) {
    throw Error("WorldDef.capacity = " + std::to_string(def.capacity) + ": must be > 0");
  }
  if (!(std::isfinite(def.dt) && def.dt > 0)) {
    throw Error("WorldDef.dt = " + std::to_string(def.dt) + ": must be > 0 (s)");
  }
  if (def.threads < 1) {
    throw Error("WorldDef.threads = " + std::to_string(def.threads) + ": must be >= 1");
  }
  if (!(std::isfinite(def.gravitational_constant) && def.gravitational_constant >= 0)) {
    throw Error("WorldDef.gravitational_constant: must be >= 0");
  }
  validate(def.material);
  validate_effects(def.effects);

  Impl& w = *impl_;
  w.def = def;
  const auto cap = static_cast<std::size_t>(def.capacity);
  for (auto* v : {&w.x, &w.y, &w.vx, &w.vy, &w.angle, &w.omega, &w.radius, &w.mass, &w.inv_mass,
                  &w.inertia, &w.inv_inertia, &w.fx, &w.fy, &w.torque, &w.gax, &w.gay}) {
    v->assign(cap, 0.0);
  }
  // Dense packings have ~3 contacts per particle; 6 leaves room for impacts.
  w.contacts.reserve(6 * cap);
  w.prev_contacts.reserve(6 * cap);
  w.chunk_contacts.resize(static_cast<std::size_t>(std::max(def.threads, 1)));
  for (auto& c : w.chunk_contacts) c.resize(6 * cap);
  w.broadphase.reserve(def.capacity);
  w.broadphase.set_margin(def.broadphase_margin);
  w.gravity_tree.reserve(def.capacity);
  w.contact_params = make_contact_params(def.material);
  w.contact_kernel =
      select_contact_kernel(def.effects.friction, def.effects.rolling, def.effects.track_failures);
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

int World::add_particle(const ParticleDef& p) {
  Impl& w = *impl_;
  if (w.n >= w.def.capacity) {
    throw Error("add_particle: world is full (capacity " + std::to_string(w.def.capacity) + ")");
  }
  for (double v : {p.x, p.y, p.vx, p.vy, p.angle, p.omega, p.radius}) {
    if (!std::isfinite(v)) {
      throw Error("add_particle " + std::to_string(w.n) + ": values must be finite");
    }
  }
  if (!(p.radius > 0)) {
    throw Error("add_particle " + std::to_string(w.n) + ": radius = " + std::to_string(p.radius) +
                ": must be > 0 (m)");
  }
  const auto k = static_cast<std::size_t>(w.n);
  w.x[k] = p.x;
  w.y[k] = p.y;
  w.vx[k] = p.vx;
  w.vy[k] = p.vy;
  w.angle[k] = p.angle;
  w.omega[k] = p.omega;
  w.radius[k] = p.radius;
  w.mass[k] = sphere_mass(w.def.material, p.radius);
  w.inv_mass[k] = 1.0 / w.mass[k];
  w.inertia[k] = sphere_inertia(w.def.material, p.radius);
  w.inv_inertia[k] = 1.0 / w.inertia[k];
  w.forces_valid = false;
  return w.n++;
}

void World::set_velocity(int id, double vx, double vy) {
  Impl& w = *impl_;
  if (id < 0 || id >= w.n) throw Error("set_velocity: no particle " + std::to_string(id));
  if (!std::isfinite(vx) || !std::isfinite(vy)) throw Error("set_velocity: must be finite");
  w.vx[static_cast<std::size_t>(id)] = vx;
  w.vy[static_cast<std::size_t>(id)] = vy;
  // Dashpot forces depend on velocity: re-evaluate before the next kick.
  w.forces_valid = false;
}

void World::set_angular_velocity(int id, double omega) {
  Impl& w = *impl_;
  if (id < 0 || id >= w.n) throw Error("set_angular_velocity: no particle " + std::to_string(id));
  if (!std::isfinite(omega)) throw Error("set_angular_velocity: must be finite");
  w.omega[static_cast<std::size_t>(id)] = omega;
  w.forces_valid = false;
}

void World::set_effects(const Effects& effects) {
  validate_effects(effects);
  Impl& w = *impl_;
  w.def.effects = effects;
  w.contact_kernel =
      select_contact_kernel(effects.friction, effects.rolling, effects.track_failures);
  w.forces_valid = false;
}

void World::set_material(const Material& material) {
  validate(material);
  Impl& w = *impl_;
  w.def.material = material;
  for (int k = 0; k < w.n; ++k) {
    const auto s = static_cast<std::size_t>(k);
    w.mass[s] = sphere_mass(material, w.radius[s]);
    w.inv_mass[s] = 1.0 / w.mass[s];
    w.inertia[s] = sphere_inertia(material, w.radius[s]);
    w.inv_inertia[s] = 1.0 / w.inertia[s];
  }
  w.contact_params = make_contact_params(material);
  w.forces_valid = false;
}

void World::set_dt(double dt) {
  if (!(std::isfinite(dt) && dt > 0)) throw Error("set_dt: dt must be > 0 (s)");
  impl_->def.dt = dt;
}

void World::set_threads(int threads) {
  if (threads < 1) throw Error("set_threads: threads must be >= 1");
  Impl& w = *impl_;
  w.def.threads = threads;
  w.chunk_contacts.resize(static_cast<std::size_t>(threads));
  for (auto& c : w.chunk_contacts) c.resize(6 * static_cast<std::size_t>(w.def.capacity));
}

void World::reset_clock() {
  impl_->time = 0;
  impl_->step_count = 0;
}

// --- the step's stages ------------------------------------------------------

void World::Impl::update_broadphase() {
  if (broadphase.margin() <= 0 && n > 0) {
    // Default margin: a tenth of the smallest radius.
    broadphase.set_margin(0.1 * *std::min_element(radius.begin(), radius.begin() + n));
  }
  counters.proxy_moves += broadphase.update(x.data(), y.data(), radius.data(), n);
}

void World::Impl::evaluate_contacts(double dt_history) {
  std::swap(contacts, prev_contacts);
  contacts.clear();
  if (!def.effects.contacts) return;
  const KernelParticles kp{x.data(),     y.data(),      vx.data(),  vy.data(),
                           omega.data(), radius.data(), mass.data()};
  const std::span<const Broadphase::Pair> pairs = broadphase.pairs();
  const std::span<const Contact> prev(prev_contacts);
  counters.contact_evaluations += static_cast<std::int64_t>(pairs.size());

  // Candidate pairs are split into one contiguous chunk per thread; chunks
  // are concatenated in order, so the contact list (and everything after it)
  // is identical for any thread count.
  const int chunks = pairs.size() < 2048 ? 1 : def.threads;
  OverlapReport worst[64];
  std::size_t counts[64];
  const std::size_t per =
      (pairs.size() + static_cast<std::size_t>(chunks) - 1) / static_cast<std::size_t>(chunks);
  auto run_chunk = [&](int c) {
    const std::size_t b = std::min(pairs.size(), per * static_cast<std::size_t>(c));
    const std::size_t e = std::min(pairs.size(), b + per);
    auto& out = chunk_contacts[static_cast<std::size_t>(c)];
    if (out.size() < e - b) out.resize(e - b);  // only if the reservation was too small
    worst[c] = {};
    contact_kernel(contact_params, kp, pairs.subspan(b, e - b), prev, dt_history, out.data(),
                   &counts[c], &worst[c]);
  };
  if (chunks == 1) {
    run_chunk(0);
  } else {
#pragma omp parallel for schedule(static, 1) num_threads(chunks)
    for (int c = 0; c < chunks; ++c) run_chunk(c);
  }
  OverlapReport w{};
  for (int c = 0; c < chunks; ++c) {
    const auto& out = chunk_contacts[static_cast<std::size_t>(c)];
    contacts.insert(contacts.end(), out.begin(),
                    out.begin() + static_cast<std::ptrdiff_t>(counts[c]));
    if (worst[c].fraction > w.fraction) w = worst[c];
  }
  if (w.fraction > contact_params.max_overlap_fraction) report_overlap(w);
}

void World::Impl::report_overlap(const OverlapReport& w) const {
  const auto i = static_cast<std::size_t>(w.i), j = static_cast<std::size_t>(w.j);
  if (std::isinf(w.fraction)) {
    throw Error("step " + std::to_string(step_count) + ": particles " + std::to_string(w.i) +
                " and " + std::to_string(w.j) + " have coincident centres");
  }
  const double speed = std::max(std::fabs(w.approach_speed), 1e-6);
  const double t_c = hertz_contact_time(def.material, radius[i], radius[j], speed);
  char msg[512];
  std::snprintf(msg, sizeof msg,
                "step %lld: particles %d and %d overlap by %.1f%% of the smaller radius "
                "(approach speed %.3g m/s): dt = %.3g s is too large for this contact; "
                "a safe dt is <= %.3g s (1/30 of its Hertz collision time)",
                static_cast<long long>(step_count), w.i, w.j, 100 * w.fraction, speed, def.dt,
                t_c / 30);
  throw Error(msg);
}

void World::Impl::accumulate_forces() {
  std::fill(fx.begin(), fx.begin() + n, 0.0);
  std::fill(fy.begin(), fy.begin() + n, 0.0);
  std::fill(torque.begin(), torque.begin() + n, 0.0);
  // Serial, in sorted contact order: the sum order (and so every bit of the
  // result) does not depend on the thread count.
  for (const Contact& c : contacts) {
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    const double tx = -c.ny, ty = c.nx;
    const double f_x = -c.fn * c.nx + c.ft * tx;  // force of j on i
    const double f_y = -c.fn * c.ny + c.ft * ty;
    fx[i] += f_x;
    fy[i] += f_y;
    fx[j] -= f_x;
    fy[j] -= f_y;
    torque[i] += (radius[i] - 0.5 * c.overlap) * c.ft + c.mr;
    torque[j] += (radius[j] - 0.5 * c.overlap) * c.ft - c.mr;
  }
  if (def.effects.track_failures) {
    for (const Contact& c : contacts) {
      counters.sliding_events += (c.flags & kSliding) ? 1 : 0;
      counters.rolling_events += (c.flags & kRolling) ? 1 : 0;
    }
  }
}

void World::Impl::evaluate_gravity(bool refresh) {
  const Effects& e = def.effects;
  if (e.gravity == GravityMode::self) {
    if (refresh) {
      const auto sz = static_cast<std::size_t>(n);
      const GravityInput in{std::span<const double>(x.data(), sz),
                            std::span<const double>(y.data(), sz),
                            std::span<const double>(mass.data(), sz),
                            std::span<const double>(radius.data(), sz), def.gravitational_constant};
      const std::span<double> ax(gax.data(), sz), ay(gay.data(), sz);
      if (e.gravity_method == GravityMethod::direct) {
        gravity_direct(in, ax, ay, def.threads);
      } else {
        gravity_tree.accelerations(in, e.tree_theta, ax, ay, def.threads);
      }
      ++counters.gravity_evaluations;
    }
    for (int k = 0; k < n; ++k) {
      fx[static_cast<std::size_t>(k)] +=
          mass[static_cast<std::size_t>(k)] * gax[static_cast<std::size_t>(k)];
      fy[static_cast<std::size_t>(k)] +=
          mass[static_cast<std::size_t>(k)] * gay[static_cast<std::size_t>(k)];
    }
  } else if (e.gravity == GravityMode::uniform) {
    for (int k = 0; k < n; ++k) {
      fx[static_cast<std::size_t>(k)] += mass[static_cast<std::size_t>(k)] * e.uniform_gravity[0];
      fy[static_cast<std::size_t>(k)] += mass[static_cast<std::size_t>(k)] * e.uniform_gravity[1];
    }
  }
}

void World::Impl::apply_drag() {
  const double c = def.effects.viscous_damping;
  if (c <= 0) return;
  for (int k = 0; k < n; ++k) {
    const auto s = static_cast<std::size_t>(k);
    fx[s] -= c * mass[s] * vx[s];
    fy[s] -= c * mass[s] * vy[s];
    torque[s] -= c * inertia[s] * omega[s];
  }
}

void World::Impl::compute_forces(double dt_history, bool refresh_gravity) {
  auto t = Clock::now();
  update_broadphase();
  stage_times.broadphase += seconds_since(t);
  t = Clock::now();
  evaluate_contacts(dt_history);
  accumulate_forces();
  stage_times.contacts += seconds_since(t);
  t = Clock::now();
  evaluate_gravity(refresh_gravity);
  apply_drag();
  stage_times.gravity += seconds_since(t);
  forces_valid = true;
}

void World::Impl::kick(double h) {
  for (int k = 0; k < n; ++k) {
    const auto s = static_cast<std::size_t>(k);
    vx[s] += h * fx[s] * inv_mass[s];
    vy[s] += h * fy[s] * inv_mass[s];
    omega[s] += h * torque[s] * inv_inertia[s];
  }
}

void World::Impl::drift(double h) {
  for (int k = 0; k < n; ++k) {
    const auto s = static_cast<std::size_t>(k);
    x[s] += h * vx[s];
    y[s] += h * vy[s];
    angle[s] += h * omega[s];
  }
}

void World::step() {
  Impl& w = *impl_;
  const double dt = w.def.dt;
  // Forces of the current state are needed for the first kick (after
  // creation, particle changes or a velocity impulse). Springs do not advance:
  // no time has passed. Gravity is refreshed (its cache may be stale).
  if (!w.forces_valid) w.compute_forces(0.0, true);

  auto t = Clock::now();
  w.kick(0.5 * dt);
  w.drift(dt);
  w.stage_times.integrate += seconds_since(t);

  const bool refresh = (w.step_count + 1) % w.def.effects.gravity_every == 0;
  w.compute_forces(dt, refresh);

  t = Clock::now();
  w.kick(0.5 * dt);
  w.stage_times.integrate += seconds_since(t);
  ++w.step_count;
  w.time += dt;
  ++w.counters.steps;
}

void World::step(int n) {
  for (int k = 0; k < n; ++k) step();
}

// --- read-only views --------------------------------------------------------

const WorldDef& World::def() const {
  return impl_->def;
}
double World::dt() const {
  return impl_->def.dt;
}
double World::time() const {
  return impl_->time;
}
std::int64_t World::step_count() const {
  return impl_->step_count;
}
int World::size() const {
  return impl_->n;
}

StateView World::state() const {
  const Impl& w = *impl_;
  const auto n = static_cast<std::size_t>(w.n);
  auto s = [n](const std::vector<double>& v) { return std::span<const double>(v.data(), n); };
  return {s(w.x),      s(w.y),    s(w.vx),      s(w.vy), s(w.angle), s(w.omega),
          s(w.radius), s(w.mass), s(w.inertia), s(w.fx), s(w.fy),    s(w.torque)};
}

std::span<const Contact> World::contacts() const {
  return impl_->contacts;
}

Energies World::energies() const {
  const Impl& w = *impl_;
  Energies e;
  for (int k = 0; k < w.n; ++k) {
    const auto s = static_cast<std::size_t>(k);
    e.kinetic_translational += 0.5 * w.mass[s] * (w.vx[s] * w.vx[s] + w.vy[s] * w.vy[s]);
    e.kinetic_rotational += 0.5 * w.inertia[s] * w.omega[s] * w.omega[s];
  }
  // Elastic energy: Hertz 2/5 k_n delta^2 (= integral of k_n delta), plus the
  // tangential and rolling springs.
  const ContactParams& cp = w.contact_params;
  for (const Contact& c : w.contacts) {
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    const double r_eff = w.radius[i] * w.radius[j] / (w.radius[i] + w.radius[j]);
    const double sqrt_rd = std::sqrt(r_eff * c.overlap);
    const double k_n = 4.0 / 3.0 * sqrt_rd * cp.e_star;
    e.elastic += 0.4 * k_n * c.overlap * c.overlap;
    if (w.def.effects.friction) {
      e.elastic += 0.5 * 8.0 * cp.g_star * sqrt_rd * c.delta_s * c.delta_s;
    }
    if (w.def.effects.rolling) {
      const double br = cp.beta * r_eff;
      e.elastic += 0.5 * 0.25 * br * br * k_n * c.delta_r * c.delta_r;
    }
  }
  if (w.def.effects.gravity == GravityMode::self && w.n > 1) {
    const auto n = static_cast<std::size_t>(w.n);
    e.gravitational = gravity_potential_energy(
        {std::span<const double>(w.x.data(), n), std::span<const double>(w.y.data(), n),
         std::span<const double>(w.mass.data(), n), std::span<const double>(w.radius.data(), n),
         w.def.gravitational_constant},
        w.def.threads);
  } else if (w.def.effects.gravity == GravityMode::uniform) {
    for (int k = 0; k < w.n; ++k) {
      const auto s = static_cast<std::size_t>(k);
      e.gravitational -= w.mass[s] * (w.def.effects.uniform_gravity[0] * w.x[s] +
                                      w.def.effects.uniform_gravity[1] * w.y[s]);
    }
  }
  return e;
}

double World::kinetic_energy() const {
  const Impl& w = *impl_;
  double e = 0;
  for (int k = 0; k < w.n; ++k) {
    const auto s = static_cast<std::size_t>(k);
    e += 0.5 * w.mass[s] * (w.vx[s] * w.vx[s] + w.vy[s] * w.vy[s]) +
         0.5 * w.inertia[s] * w.omega[s] * w.omega[s];
  }
  return e;
}

const Counters& World::counters() const {
  return impl_->counters;
}
const StageTimes& World::stage_times() const {
  return impl_->stage_times;
}
void World::reset_counters() {
  impl_->counters = {};
  impl_->stage_times = {};
}

}  // namespace rubble
