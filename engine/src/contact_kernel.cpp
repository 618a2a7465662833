// contact_kernel.cpp — the hot loop of the contact stage (see contact_kernel.hpp).
#include "contact_kernel.hpp"

#include <algorithm>
#include <cmath>

namespace rubble {

namespace {

bool key_less(const Contact& c, std::int32_t i, std::int32_t j) {
  return c.i != i ? c.i < i : c.j < j;
}

// One kernel per combination of effects: the disabled terms are compiled
// out, so no contact pays a branch for an effect its scene does not use.
template <bool kWithFriction, bool kWithRolling, bool kWithFailures>
void contact_kernel(const ContactParams& cp, const KernelParticles& p,
                    std::span<const Broadphase::Pair> pairs, std::span<const Contact> prev,
                    double dt_h, Contact* out, std::size_t* out_count, OverlapReport* worst) {
  std::size_t count = 0;
  if (pairs.empty()) {
    *out_count = 0;
    return;
  }
  // Merge-join cursor into the previous contacts (both sorted by (i, j)).
  const Contact* hist = std::lower_bound(
      prev.data(), prev.data() + prev.size(), pairs.front(),
      [](const Contact& c, const Broadphase::Pair& k) { return key_less(c, k.i, k.j); });
  const Contact* hist_end = prev.data() + prev.size();

  for (const Broadphase::Pair& pr : pairs) {
    const int i = pr.i, j = pr.j;
    const double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
    const double ri = p.radius[i], rj = p.radius[j];
    const double sum_r = ri + rj;
    const double d2 = dx * dx + dy * dy;
    if (d2 >= sum_r * sum_r) continue;  // not touching: history (if any) is dropped
    if (d2 == 0) {
      // Coincident centres have no normal; report them instead of a NaN.
      *worst = {INFINITY, i, j, 0.0};
      continue;
    }

    const double d = std::sqrt(d2);
    const double nx = dx / d, ny = dy / d;
    const double tx = -ny, ty = nx;
    const double delta = sum_r - d;
    const double a_i = ri - 0.5 * delta, a_j = rj - 0.5 * delta;  // centre -> contact point
    const double r_eff = ri * rj / sum_r;
    const double m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);

    // Relative velocity of i's surface w.r.t. j's at the contact point.
    const double dvx = p.vx[i] - p.vx[j], dvy = p.vy[i] - p.vy[j];
    const double u_n = dvx * nx + dvy * ny;  // d(delta)/dt
    const double u_s = dvx * tx + dvy * ty + p.omega[i] * a_i + p.omega[j] * a_j;

    // Normal: Hertz spring + calibrated dashpot, no attraction.
    const double sqrt_rd = std::sqrt(r_eff * delta);
    const double k_n = 4.0 / 3.0 * sqrt_rd * cp.e_star;  // F_el = k_n * delta
    const double s_n = 2.0 * cp.e_star * sqrt_rd;        // dF_el/d(delta)
    const double gamma_n = cp.damp_n * std::sqrt(m_eff * s_n);
    double fn = k_n * delta + gamma_n * u_n;
    if (fn < 0) fn = 0;

    // Find this pair's history (delta_s, delta_r) if it was touching.
    while (hist != hist_end && key_less(*hist, i, j)) ++hist;
    double delta_s = 0, delta_r = 0;
    if (hist != hist_end && hist->i == i && hist->j == j) {
      delta_s = hist->delta_s;
      delta_r = hist->delta_r;
    }

    std::uint32_t flags = 0;
    double ft = 0, mr = 0;
    if constexpr (kWithFriction) {
      // Mindlin-Deresiewicz spring-dashpot, Coulomb cap on the total.
      const double k_t = 8.0 * cp.g_star * sqrt_rd;
      const double gamma_s = cp.damp_s * std::sqrt(m_eff * k_t);
      delta_s += u_s * dt_h;
      ft = -k_t * delta_s - gamma_s * u_s;
      const double cap = cp.friction * fn;
      if (std::fabs(ft) > cap) {
        ft = std::copysign(cap, ft);
        // The spring alone carries the capped force (slip), which stays
        // bounded as delta -> 0 (k_t ~ delta^(1/2)).
        delta_s = -ft / k_t;
        if constexpr (kWithFailures) flags |= kSliding;
      }
    }
    if constexpr (kWithRolling) {
      const double br = cp.beta * r_eff;
      const double k_r = 0.25 * br * br * k_n;
      const double c_r = 0.25 * br * br * gamma_n;
      const double omega_r = p.omega[i] - p.omega[j];
      delta_r += omega_r * dt_h;
      mr = -(k_r * delta_r + c_r * omega_r);
      const double cap = 0.525 * fn * br;
      if (std::fabs(mr) > cap) {
        mr = std::copysign(cap, mr);
        delta_r = -mr / k_r;
        if constexpr (kWithFailures) flags |= kRolling;
      }
    }

    const double frac = delta / std::min(ri, rj);
    if (frac > worst->fraction) *worst = {frac, i, j, u_n};

    Contact& c = out[count++];
    c.i = i;
    c.j = j;
    c.nx = nx;
    c.ny = ny;
    c.overlap = delta;
    c.fn = fn;
    c.ft = ft;
    c.mr = mr;
    c.delta_s = delta_s;
    c.delta_r = delta_r;
    c.flags = flags;
  }
  *out_count = count;
}

}  // namespace

ContactKernelFn select_contact_kernel(bool friction, bool rolling, bool track) {
  const int key = (friction ? 4 : 0) | (rolling ? 2 : 0) | (track ? 1 : 0);
  switch (key) {
    case 0:
      return contact_kernel<false, false, false>;
    case 1:
      return contact_kernel<false, false, true>;
    case 2:
      return contact_kernel<false, true, false>;
    case 3:
      return contact_kernel<false, true, true>;
    case 4:
      return contact_kernel<true, false, false>;
    case 5:
      return contact_kernel<true, false, true>;
    case 6:
      return contact_kernel<true, true, false>;
    default:
      return contact_kernel<true, true, true>;
  }
}

}  // namespace rubble
