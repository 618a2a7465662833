// world_impl.hpp — the private state of rubble::World (engine-internal).
//
// Hot particle data live in structure-of-arrays vectors sized to the world's
// capacity at creation; nothing here grows inside step() unless the contact
// count exceeds its (generous) reservation.
#pragma once

#include <cstdint>
#include <vector>

#include "broadphase.hpp"
#include "contact_kernel.hpp"
#include "rubble/gravity.hpp"
#include "rubble/world.hpp"

namespace rubble {

struct World::Impl {
  WorldDef def;
  int n = 0;  // particles in use
  std::int64_t step_count = 0;
  double time = 0;

  // Particle state, each (capacity).
  std::vector<double> x, y;      // position (m)
  std::vector<double> vx, vy;    // velocity (m/s)
  std::vector<double> angle;     // (rad)
  std::vector<double> omega;     // (rad/s)
  std::vector<double> radius;    // (m)
  std::vector<double> mass;      // (kg)
  std::vector<double> inv_mass;  // 1/m (1/kg)
  std::vector<double> inertia;   // J (kg m^2)
  std::vector<double> inv_inertia;
  std::vector<double> fx, fy;  // total force (N), last evaluation
  std::vector<double> torque;  // total torque (N m), last evaluation
  // Gravity accelerations of the last gravity evaluation (m/s^2), kept
  // between refreshes when gravity_every > 1 (part of the checkpoint).
  std::vector<double> gax, gay;

  // Contacts touching after the last force evaluation, sorted by (i, j);
  // holds the history variables (delta_s, delta_r). prev_contacts is the
  // double buffer the merge-join reads from.
  std::vector<Contact> contacts;  // (n_contacts)
  std::vector<Contact> prev_contacts;
  // Per-thread kernel output, concatenated in chunk order (threads x reserve).
  std::vector<std::vector<Contact>> chunk_contacts;

  Broadphase broadphase;
  ContactParams contact_params;              // derived from material, rebuilt on change
  ContactKernelFn contact_kernel = nullptr;  // chosen once from the effects
  GravityTree gravity_tree;

  Counters counters;
  StageTimes stage_times;
  bool forces_valid = false;  // forces of the current state computed

  // The stages of step(), in order (world.cpp).
  void kick(double h);
  void drift(double h);
  void compute_forces(double dt_history, bool refresh_gravity);
  void update_broadphase();
  void evaluate_contacts(double dt_history);
  void accumulate_forces();
  void evaluate_gravity(bool refresh);
  void apply_drag();
  [[noreturn]] void report_overlap(const OverlapReport& worst) const;
};

}  // namespace rubble
