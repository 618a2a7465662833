// contact_stage.cpp — the contact stage of a step: the candidate pairs
// through the contact kernel (contact_kernel.cpp), in one chunk or in one
// chunk per thread (contact_partition.hpp), into the sorted contact list and
// the force totals; then the step errors of the contacts found.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "world_impl.hpp"

namespace rubble {

void World::Impl::begin_contacts(ContactRun& run, double dt_history, bool bodies_packed,
                                 int max_chunks) {
  // The pair list is the one the history was written for: read it by index.
  run.history_by_index = partition.history_is_for(broadphase.version());
  // Otherwise the history comes from the last contacts (merge-joined), kept
  // in prev_contacts; else the list is rewritten in place (one buffer, not
  // two, in the cache).
  if (!run.history_by_index) std::swap(contacts, prev_contacts);
  contacts.clear();
  run.chunks = 0;
  run.gathered = false;
  if (!def.effects.contacts) {
    partition.forget_history();
    return;
  }
  run.dt_history = dt_history;
  run.pairs = broadphase.pairs();
  run.prev = prev_contacts;
  if (!bodies_packed) {
    for (int k = 0; k < n; ++k) {
      const auto s = static_cast<std::size_t>(k);
      bodies[s] = {x[s], y[s], vx[s], vy[s], omega[s], radius[s], mass[s]};
    }
  }
  counters.contact_evaluations += static_cast<std::int64_t>(run.pairs.size());
  partition.fit(run.pairs.size());
  // The omega dt bound for the dt of this step (set_dt and set_material may
  // have changed either since the last one).
  contact_params.max_stiffness_per_mass = (kMaxOmegaDt / def.dt) * (kMaxOmegaDt / def.dt);

  // Candidate pairs are split into one contiguous chunk per thread, of whole
  // particles (see ContactPartition); chunks are concatenated in order, so the
  // contact list (and everything after it) is identical for any thread count.
  run.chunks = std::min(threads_for(run.pairs.size(), kMinParallelPairs), max_chunks);
  // Chunk 0 writes straight into the list (resize does not initialise).
  contacts.resize(run.pairs.size());
  if (run.chunks > 1) {
    partition.update(broadphase, n, run.chunks, run.prev);
    run.gathered = partition.any_gathered();
  }
}

void World::Impl::contact_chunk(ContactRun& run, int c) {
  KernelOutput& o = run.outs[c];
  o.total_fx = fx.data();
  o.total_fy = fy.data();
  o.total_torque = torque.data();
  PairHistory* history = partition.pair_history();
  if (run.chunks == 1) {
    std::fill_n(fx.begin(), n, 0.0);
    std::fill_n(fy.begin(), n, 0.0);
    std::fill_n(torque.begin(), n, 0.0);
    o.contacts = contacts.data();
    o.hist_in = run.history_by_index ? history : nullptr;
    o.hist_out = history;
    contact_pass(contact_params, bodies.data(), run.pairs, run.prev, run.dt_history, o);
    return;
  }
  // Chunk c writes its contacts in place from its first pair's index on (it
  // has at most as many contacts as pairs), so that the list needs no buffer
  // per chunk; compact_contacts() moves them down afterwards.
  const std::int32_t* first_i = broadphase.first_of_i();
  const auto p0 = static_cast<std::size_t>(partition.first_particle(c));
  const auto p1 = static_cast<std::size_t>(partition.first_particle(c + 1));
  const auto b = static_cast<std::size_t>(first_i[p0]);
  const auto e = static_cast<std::size_t>(first_i[p1]);
  std::fill(fx.begin() + p0, fx.begin() + p1, 0.0);
  std::fill(fy.begin() + p0, fy.begin() + p1, 0.0);
  std::fill(torque.begin() + p0, torque.begin() + p1, 0.0);
  o.contacts = contacts.data() + b;
  // No gathered particle: the pass without the checks (Sink::kTotals).
  o.pair_gathered = run.gathered ? partition.pair_gathered() + b : nullptr;
  o.forces = partition.pair_forces() + b;
  o.hist_in = run.history_by_index ? history + b : nullptr;
  o.hist_out = history + b;
  contact_pass(contact_params, bodies.data(), run.pairs.subspan(b, e - b), run.prev, run.dt_history,
               o);
}

void World::Impl::contacts_in_one_chunk(double dt_history, bool bodies_packed) {
  ContactRun run;
  begin_contacts(run, dt_history, bodies_packed, 1);
  if (run.chunks == 0) return;
  contact_chunk(run, 0);
  finish_contacts(run);
}

namespace {

using Clock = std::chrono::steady_clock;

// Moves chunk c's contacts (written from its first pair's index on) down to
// `to`, behind the previous chunk's. A move only writes below its own source
// and above the earlier chunks' destinations, so moves in chunk order are
// safe.
void move_chunk_down(World::Impl& w, const ContactRun& run, int c, std::size_t to) {
  Contact* base = w.contacts.data();
  const auto from =
      static_cast<std::size_t>(w.broadphase.first_of_i()[w.partition.first_particle(c)]);
  if (to != from) std::copy(base + from, base + from + run.outs[c].count, base + to);
}

}  // namespace

double World::Impl::contacts_then_particles(ContactRun& run, ParticlePass pass) {
  const int chunks = run.chunks;
  const double max_overlap = contact_params.max_overlap_fraction;
  int team = 1;
  double particles_s = 0;
#pragma omp parallel num_threads(chunks)
  {
    const int nt = omp_get_num_threads();
    const int t = omp_get_thread_num();
    if (t == 0) team = nt;
    for (int c = t; c < chunks; c += nt) contact_chunk(run, c);
    if (run.gravity_slice) {
      const auto t0 = Clock::now();
      evaluate_slice_in_team();
      if (t == 0) run.gravity_s = std::chrono::duration<double>(Clock::now() - t0).count();
    }
#pragma omp barrier
    // With two chunks the one move is made by the thread that wrote them
    // (its cache holds them).
    if (chunks == 2 && nt == 2 && t == 1) move_chunk_down(*this, run, 1, run.outs[0].count);
    // The particle pass in the same team, unless the checks of
    // finish_contacts() will throw: then the state stays as it was before
    // the pass. Every thread reads the same outputs, so all decide alike.
    bool failing = false;
    for (int c = 0; c < chunks; ++c) {
      failing =
          failing || run.outs[c].worst.fraction > max_overlap || run.outs[c].stiffness_excess > 0;
    }
    if (!failing) {
      const auto items = static_cast<std::size_t>(n), ut = static_cast<std::size_t>(t),
                 un = static_cast<std::size_t>(nt);
      const auto t0 = Clock::now();
      particle_range(pass, items * ut / un, items * (ut + 1) / un, t, run.gathered);
      if (t == 0) particles_s = std::chrono::duration<double>(Clock::now() - t0).count();
    }
  }
  std::size_t count = run.outs[0].count;
  for (int c = 1; c < chunks; ++c) {
    if (!(chunks == 2 && team == 2)) move_chunk_down(*this, run, c, count);
    count += run.outs[c].count;
  }
  contacts.resize(count);  // shrinks: the moved contacts stay
  finish_contacts(run);
  if (pass == ParticlePass::kCloseAndOpen) collect_escapes(team);
  return particles_s;
}

void World::Impl::finish_contacts(ContactRun& run) {
  if (run.chunks == 1) contacts.resize(run.outs[0].count);
  partition.history_written_for(broadphase.version());
  OverlapReport worst{};
  double excess = -INFINITY;
  for (int c = 0; c < run.chunks; ++c) {
    if (run.outs[c].worst.fraction > worst.fraction) worst = run.outs[c].worst;
    excess = std::max(excess, run.outs[c].stiffness_excess);
    counters.sliding_events += run.outs[c].sliding;
    counters.rolling_events += run.outs[c].rolling;
  }
  const bool overlap_error = worst.fraction > contact_params.max_overlap_fraction;
  if ((overlap_error || excess > 0) && run.gathered) [[unlikely]] {
    // The totals the failed step leaves are those of one thread: complete.
    partition.sum_gathered_totals(broadphase, 0, static_cast<std::size_t>(n), fx.data(), fy.data(),
                                  torque.data());
    run.gathered = false;
  }
  if (overlap_error) report_overlap(worst);
  if (excess > 0) [[unlikely]] {
    report_stiffness();
  }
}

}  // namespace rubble
