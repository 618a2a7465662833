// impact.cpp — resolving an [impact] table on a concrete aggregate.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "rubble/aggregate.hpp"
#include "rubble/error.hpp"

namespace rubble {

namespace {

// |sum_c f_c . r_c| per particle: the trace of the stress numerator, large
// on force chains (no areas needed).
std::vector<double> virial_magnitude(const World& world) {
  std::vector<double> v(static_cast<std::size_t>(world.size()), 0.0);
  for (const Contact& c : world.contacts()) {
    // f . r = -fn * (r_i - overlap/2) for both particles of the pair.
    v[static_cast<std::size_t>(c.i)] += c.fn;
    v[static_cast<std::size_t>(c.j)] += c.fn;
  }
  const StateView s = world.state();
  for (std::size_t k = 0; k < v.size(); ++k) v[k] *= s.radius[k];
  return v;
}

// The size filter of "surface" and "interior": the diameter (exact, for the
// discrete distributions) or the mass in mean particle masses (within
// kImpactMassTolerance, for continuous ones).
bool size_ok(const ImpactSpec& spec, const StateView& s, double m_bar, std::size_t q) {
  if (spec.diameter > 0) return std::fabs(2 * s.radius[q] - spec.diameter) <= 1e-6 * spec.diameter;
  if (spec.mass_over_mean > 0) {
    return std::fabs(s.mass[q] / m_bar - spec.mass_over_mean) <=
           kImpactMassTolerance * spec.mass_over_mean;
  }
  return true;
}

// The outermost particle whose disk the ray from (cx, cy) at angle a (rad)
// crosses, -1 if none.
int surface_particle(const StateView& s, double cx, double cy, double a) {
  const double ux = std::cos(a), uy = std::sin(a);
  double best = -1;
  int target = -1;
  for (std::size_t q = 0; q < s.size(); ++q) {
    const double dx = s.x[q] - cx, dy = s.y[q] - cy;
    const double along = dx * ux + dy * uy;
    const double across = std::fabs(-dx * uy + dy * ux);
    if (along <= 0 || across > s.radius[q]) continue;
    // Far end of the chord the ray cuts through this disk.
    const double exit = along + std::sqrt(s.radius[q] * s.radius[q] - across * across);
    if (exit > best) {
      best = exit;
      target = static_cast<int>(q);
    }
  }
  return target;
}

}  // namespace

void chain_direction(const World& world, int p, double out[2]) {
  const StateView s = world.state();
  // Fabric of the contact forces on p: S = sum_c f_c (x) r_c, f the force of
  // the neighbour on p (compressive: f points from the contact into p, i.e.
  // along -r), so the most negative eigenvalue is the chain axis.
  double sxx = 0, sxy = 0, syy = 0;
  int n = 0;
  for (const Contact& c : world.contacts()) {
    if (c.i != p && c.j != p) continue;
    const double sign = c.i == p ? 1.0 : -1.0;        // n points from i to j
    const double rx = sign * c.nx, ry = sign * c.ny;  // unit, centre -> contact
    const double tx = -c.ny, ty = c.nx;
    const double fx = sign * (-c.fn * c.nx + c.ft * tx), fy = sign * (-c.fn * c.ny + c.ft * ty);
    sxx += fx * rx;
    sxy += 0.5 * (fx * ry + fy * rx);
    syy += fy * ry;
    ++n;
  }
  out[0] = out[1] = 0;
  if (n == 0) return;
  // Eigenvector of the smaller eigenvalue of the symmetric 2x2 tensor.
  const double theta = 0.5 * std::atan2(2 * sxy, sxx - syy);  // major axis
  double ex = -std::sin(theta), ey = std::cos(theta);         // minor axis
  const auto [cx, cy] = centre_of_mass(s);
  const auto k = static_cast<std::size_t>(p);
  if (ex * (cx - s.x[k]) + ey * (cy - s.y[k]) < 0) {
    ex = -ex;
    ey = -ey;
  }
  out[0] = ex;
  out[1] = ey;
}

ContactCage contact_cage(const World& world, int p) {
  std::vector<double> angles;
  for (const Contact& c : world.contacts()) {
    if (c.i != p && c.j != p) continue;
    const double sign = c.i == p ? 1.0 : -1.0;  // n points from i to j
    angles.push_back(std::atan2(sign * c.ny, sign * c.nx));
  }
  ContactCage cage;
  cage.contacts = static_cast<int>(angles.size());
  cage.largest_gap = 2 * std::numbers::pi;
  if (angles.size() < 2) return cage;
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2 * std::numbers::pi - angles.back();  // across +-pi
  for (std::size_t k = 1; k < angles.size(); ++k) gap = std::max(gap, angles[k] - angles[k - 1]);
  cage.largest_gap = gap;
  return cage;
}

ImpactPlan plan_impact(const ImpactSpec& spec, const World& world, const Units& units) {
  const StateView s = world.state();
  const int n = static_cast<int>(s.size());
  if (n == 0) throw Error("impact: the aggregate is empty");
  const auto [cx, cy] = centre_of_mass(s);
  const double m_bar = units.m_bar;  // the mean particle mass of this aggregate
  ImpactPlan plan;
  char buf[256];

  if (spec.target == "id") {
    if (spec.id < 0 || spec.id >= n) {
      throw Error("impact: id = " + std::to_string(spec.id) + ": the aggregate has " +
                  std::to_string(n) + " particles");
    }
    plan.target = spec.id;
    std::snprintf(buf, sizeof buf, "particle %d", plan.target);
  } else if (spec.target == "surface") {
    // The surface particle at the polar angle: the outermost particle whose
    // disk the ray from the COM crosses (the one the ray leaves the aggregate
    // through). With a diameter, the nearest angle (stepping 0.1 degree to
    // either side, the smaller deviation first) whose surface particle has
    // that diameter (or mass): filtering the candidates instead would pick a
    // particle of that size buried under a surface particle of another size.
    plan.target = -1;
    double used = spec.polar_angle_deg;
    for (int k = 0; k <= 1800 && plan.target < 0; ++k) {
      for (int side : {1, -1}) {
        if (k == 0 && side < 0) continue;
        const double deg = spec.polar_angle_deg + side * 0.1 * k;
        const int p = surface_particle(s, cx, cy, deg * std::numbers::pi / 180);
        if (p >= 0 && size_ok(spec, s, m_bar, static_cast<std::size_t>(p))) {
          plan.target = p;
          used = deg;
          break;
        }
      }
    }
    if (used != spec.polar_angle_deg) {
      char size[64];
      if (spec.diameter > 0) {
        std::snprintf(size, sizeof size, "d = %g m", spec.diameter);
      } else {
        std::snprintf(size, sizeof size, "M = %g m_bar (+-%g%%)", spec.mass_over_mean,
                      100 * kImpactMassTolerance);
      }
      std::snprintf(buf, sizeof buf,
                    "surface particle %d at polar angle %.1f deg (nearest to %.1f deg with %s)",
                    plan.target, used, spec.polar_angle_deg, size);
    } else {
      std::snprintf(buf, sizeof buf, "surface particle %d at polar angle %.1f deg", plan.target,
                    spec.polar_angle_deg);
    }
  } else if (spec.target == "boulder") {
    double best = 1e300;
    for (int k = 0; k < n; ++k) {
      const double err =
          std::fabs(2 * s.radius[static_cast<std::size_t>(k)] - spec.boulder_diameter);
      if (err < best) {
        best = err;
        plan.target = k;
      }
    }
    if (best > 0.01 * spec.boulder_diameter) {
      throw Error("impact: no boulder of diameter " + std::to_string(spec.boulder_diameter) +
                  " m in the aggregate");
    }
    std::snprintf(buf, sizeof buf, "boulder %d (d = %.1f m)", plan.target, spec.boulder_diameter);
  } else {  // interior: nearest centre to the point (m, from the COM)
    std::vector<double> vir;
    double median = 0;
    if (spec.on_chain) {
      vir = virial_magnitude(world);
      std::vector<double> loaded;
      for (double v : vir) {
        if (v > 0) loaded.push_back(v);
      }
      if (loaded.empty()) throw Error("impact: on_chain: the aggregate has no contacts");
      std::nth_element(loaded.begin(),
                       loaded.begin() + static_cast<std::ptrdiff_t>(loaded.size() / 2),
                       loaded.end());
      median = loaded[loaded.size() / 2];
    }
    // The nearest particle to the point that passes every filter: size, on a
    // chain, and caged by at least min_contacts contacts (a particle held by
    // two nearly collinear contacts flies into a pore when kicked sideways,
    // and the kick then tests nothing about the network).
    double best = 1e300;
    ContactCage cage;
    for (int k = 0; k < n; ++k) {
      const auto q = static_cast<std::size_t>(k);
      if (!size_ok(spec, s, m_bar, q)) continue;
      if (spec.on_chain && !(vir[q] > median)) continue;
      const double d = std::hypot(s.x[q] - cx - spec.point[0], s.y[q] - cy - spec.point[1]);
      if (!(d < best)) continue;
      const ContactCage c = contact_cage(world, k);
      if (spec.min_contacts > 0 &&
          (c.contacts < spec.min_contacts || !(c.largest_gap < std::numbers::pi))) {
        continue;
      }
      best = d;
      plan.target = k;
      cage = c;
    }
    std::snprintf(buf, sizeof buf,
                  "interior particle %d near (%.1f, %.1f) m (%d contacts, largest gap %.0f deg)",
                  plan.target, spec.point[0], spec.point[1], cage.contacts,
                  cage.largest_gap * 180 / std::numbers::pi);
  }
  if (plan.target < 0) throw Error("impact: no particle matches the target");
  std::string desc = buf;

  const auto t = static_cast<std::size_t>(plan.target);
  double dx = 0, dy = 0;
  if (spec.direction == "center") {
    dx = cx - s.x[t];
    dy = cy - s.y[t];
    desc += ", toward the centre of mass";
  } else {
    double base = 0;
    if (spec.direction == "chain") {
      double axis[2];
      chain_direction(world, plan.target, axis);
      if (axis[0] == 0 && axis[1] == 0) {
        throw Error("impact: particle " + std::to_string(plan.target) +
                    " has no contacts, so no local force chain");
      }
      base = std::atan2(axis[1], axis[0]);
      std::snprintf(buf, sizeof buf, ", %.0f deg from its local chain", spec.angle_deg);
    } else {
      std::snprintf(buf, sizeof buf, ", at %.0f deg", spec.angle_deg);
    }
    const double a = base + spec.angle_deg * std::numbers::pi / 180;
    dx = std::cos(a);
    dy = std::sin(a);
    desc += buf;
  }
  const double len = std::hypot(dx, dy);
  if (!(len > 0)) throw Error("impact: the target is at the centre of mass; give a direction");
  plan.direction[0] = dx / len;
  plan.direction[1] = dy / len;
  plan.speed = spec.speed > 0 ? spec.speed : spec.u_impact * units.v0;
  plan.u_impact = plan.speed / units.v0;
  // The paper states each impact by its nondimensional momentum M u_impact
  // (in m_bar v0; 17.80 for its a, boulder and power-law cases).
  const double m_rel = s.mass[t] / m_bar;
  std::snprintf(buf, sizeof buf, ", u_impact = %.4g (%.4g m/s), M = %.3g m_bar, momentum %.4g",
                plan.u_impact, plan.speed, m_rel, m_rel * plan.u_impact);
  plan.description = desc + buf;
  return plan;
}

}  // namespace rubble
