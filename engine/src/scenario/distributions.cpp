// distributions.cpp — seeded random numbers and particle size distributions.
#include <algorithm>
#include <cmath>

#include "rubble/aggregate.hpp"
#include "rubble/error.hpp"

namespace rubble {

std::uint64_t Random::next_u64() {
  // splitmix64 (Steele, Lea & Flood 2014): fixed, portable output.
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

std::vector<double> generate_diameters(const ParticleSpec& spec, const Material& material,
                                       std::uint64_t seed) {
  Random rng(seed);
  std::vector<double> d;
  if (spec.distribution == "bidisperse") {
    // Equal numbers of each diameter, then a seeded shuffle.
    for (int k = 0; k < spec.count; ++k) {
      d.push_back(spec.diameters[static_cast<std::size_t>(k) % spec.diameters.size()]);
    }
  } else if (spec.distribution == "powerlaw") {
    // Inverse of the truncated CDF P(>d) = (d^-a - dmax^-a)/(dmin^-a - dmax^-a).
    const double a = spec.exponent;
    const double lo = std::pow(spec.d_max, -a), hi = std::pow(spec.d_min, -a);
    auto draw = [&] { return std::pow(lo + rng.uniform() * (hi - lo), -1.0 / a); };
    if (spec.total_mass > 0) {
      double mass = 0;
      while (mass < spec.total_mass) {
        const double di = draw();
        d.push_back(di);
        mass += sphere_mass(material, 0.5 * di);
        if (d.size() > 10000000) throw Error("powerlaw: total_mass needs > 1e7 particles");
      }
    } else {
      for (int k = 0; k < spec.count; ++k) d.push_back(draw());
    }
  } else {
    throw Error("generate_diameters: no distribution given");
  }
  // Fisher-Yates with our own generator (std::shuffle is not portable).
  for (std::size_t k = d.size(); k > 1; --k) {
    const auto j = static_cast<std::size_t>(rng.uniform() * static_cast<double>(k));
    std::swap(d[k - 1], d[std::min(j, k - 1)]);
  }
  return d;
}

double propose_dt(const Material& material, double r_min, double speed,
                  double steps_per_collision) {
  return hertz_contact_time(material, r_min, r_min, speed) / steps_per_collision;
}

}  // namespace rubble
