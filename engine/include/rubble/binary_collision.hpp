// rubble/binary_collision.hpp — a head-on collision of two spheres, the
// calibration experiment of the contact model (`rubble collide`).
#pragma once

#include "rubble/material.hpp"

namespace rubble {

struct BinaryCollisionResult {
  double restitution = 0;             // -(relative speed after)/(relative speed before)
  double duration_s = 0;              // time in contact (s)
  double max_overlap_m = 0;           // largest overlap (m)
  int steps_per_contact = 0;          // steps spent in contact
  double dt = 0;                      // step used (s)
  double analytic_duration_s = 0;     // elastic Hertz value
  double analytic_max_overlap_m = 0;  // elastic Hertz value
  double energy_ratio = 0;            // total energy after / before
};

// Two spheres of diameters d1, d2 (m) approach head on at relative speed v
// (m/s), without gravity, with the given material. dt = Hertz time /
// steps_per_contact. Throws rubble::Error for non-positive inputs.
BinaryCollisionResult simulate_binary_collision(const Material& material, double d1, double d2,
                                                double speed, double steps_per_contact = 50);

}  // namespace rubble
