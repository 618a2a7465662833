// cmd_collide.cpp — `rubble collide`: a head-on binary collision with the
// paper's material, the calibration experiment of the contact model.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "commands.hpp"
#include "rubble/binary_collision.hpp"
#include "rubble/console/validate.hpp"
#include "rubble/error.hpp"
#include "rubble/material.hpp"

namespace rubble::cli {

namespace {
constexpr double kMaxOverlapFraction = 0.1;
}  // namespace

void add_collide_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "collide", "Head-on collision of two spheres: restitution, duration, max overlap");
  struct Options {
    double d1 = 10, d2 = 10, speed = 0.05, restitution = 0.4, steps = 50;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("--d1", opt->d1, "Diameter of sphere 1 (m)")
      ->check(console::number_in(0, 1e6, true))
      ->capture_default_str();
  cmd->add_option("--d2", opt->d2, "Diameter of sphere 2 (m)")
      ->check(console::number_in(0, 1e6, true))
      ->capture_default_str();
  cmd->add_option("--speed", opt->speed, "Relative approach speed (m/s)")
      ->check(console::number_in(0, 1e6, true))
      ->capture_default_str();
  cmd->add_option("--restitution", opt->restitution, "Restitution eps_n = eps_s in (0, 1]")
      ->check(console::number_in(0, 1, true))
      ->capture_default_str();
  cmd->add_option("--steps-per-contact", opt->steps, "dt = Hertz time / this")
      ->check(console::number_in(1, 1e6))
      ->capture_default_str();
  cmd->add_flag("--json", opt->json, "Print one JSON object");
  cmd->callback([opt] {
    Material m;
    m.restitution_n = m.restitution_s = opt->restitution;
    // Hertz theory describes small overlaps; far beyond them the simulated
    // spheres pass through each other (restitution -1, duration 0).
    const double r_min = 0.5 * std::min(opt->d1, opt->d2);
    const double peak = hertz_max_overlap(m, 0.5 * opt->d1, 0.5 * opt->d2, opt->speed);
    if (!(peak <= kMaxOverlapFraction * r_min)) {
      const double v_max =
          opt->speed * std::pow(kMaxOverlapFraction * r_min / peak, 1.25);  // delta ~ v^(4/5)
      char b[300];
      std::snprintf(b, sizeof b,
                    "--speed %g m/s: the Hertz peak overlap would be %.3g m, %.3g%% of the "
                    "smaller radius; the contact model holds for overlaps below %.0f%% "
                    "(here: --speed <= %.3g m/s)",
                    opt->speed, peak, 100 * peak / r_min, 100 * kMaxOverlapFraction, v_max);
      throw Error(b);
    }
    const BinaryCollisionResult r =
        simulate_binary_collision(m, opt->d1, opt->d2, opt->speed, opt->steps);
    if (opt->json) {
      std::printf(
          "{\"restitution\": %.9g, \"duration_s\": %.9g, \"max_overlap_m\": %.9g, "
          "\"steps_per_contact\": %d, \"dt_s\": %.9g, \"hertz_duration_s\": %.9g, "
          "\"hertz_max_overlap_m\": %.9g}\n",
          r.restitution, r.duration_s, r.max_overlap_m, r.steps_per_contact, r.dt,
          r.analytic_duration_s, r.analytic_max_overlap_m);
      return;
    }
    std::printf("head-on collision: d1 = %g m, d2 = %g m, v = %g m/s, eps = %g\n", opt->d1, opt->d2,
                opt->speed, opt->restitution);
    std::printf("  restitution        %.6f\n", r.restitution);
    std::printf("  contact duration   %.6g s   (elastic Hertz: %.6g s)\n", r.duration_s,
                r.analytic_duration_s);
    std::printf("  max overlap        %.6g m   (elastic Hertz: %.6g m)\n", r.max_overlap_m,
                r.analytic_max_overlap_m);
    std::printf("  steps per contact  %d       (dt = %.4g s)\n", r.steps_per_contact, r.dt);
  });
}

}  // namespace rubble::cli
