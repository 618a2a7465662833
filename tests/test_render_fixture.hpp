// test_render_fixture.hpp — a small deterministic packing with known fields
// for the renderer's tests, and the golden-image comparison.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "rubble/render/image.hpp"
#include "rubble/render/layers.hpp"

namespace rubble::render::testing {

// A hexagonal packing of bi-disperse discs (radius 1 and 0.8 alternating)
// inside a circle of radius 9, with fields built from closed formulas:
// - stress0: a strong "force chain" along the line y = 0.3 x (down to
//   about -120) over a weak background growing towards the centre;
// - velocities: a radial pulse out of the impacted particle (the leftmost
//   one), u = 5 exp(-d / 2.5), so speeds span 5 .. ~0.002;
// - stress tensor: s11, s22 follow the pulse; s12 and s21 differ so the two
//   shear layers differ;
// - contacts: neighbours closer than 2.1, with sliding / rolling flags on
//   a fixed index pattern; the 3 particles nearest the impact lose all
//   their contacts (coordination 0 = scattered).
struct Packing {
  std::vector<double> x, y, r, vx, vy, stress0, stress;
  std::vector<ContactPair> contacts;
  std::vector<std::int32_t> coordination;
  int impacted = 0;

  Packing() {
    const double spacing = 2.0;
    for (int row = -6; row <= 6; ++row) {
      for (int col = -6; col <= 6; ++col) {
        const double px = spacing * (col + 0.5 * (row & 1));
        const double py = spacing * std::sqrt(3.0) / 2 * row;
        if (std::hypot(px, py) > 9) continue;
        x.push_back(px);
        y.push_back(py);
        r.push_back(x.size() % 2 ? 0.98 : 0.8);
      }
    }
    const std::size_t n = x.size();
    impacted = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (x[i] < x[std::size_t(impacted)]) impacted = int(i);
    const double ix = x[std::size_t(impacted)], iy = y[std::size_t(impacted)];
    vx.resize(n), vy.resize(n), stress0.resize(n), stress.resize(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const double line = std::fabs(y[i] - 0.3 * x[i]) / std::sqrt(1.09);
      const double centre = 1 - std::hypot(x[i], y[i]) / 9;
      stress0[i] = -120 * std::exp(-line * line / 3) - 25 * centre;
      const double dx = x[i] - ix, dy = y[i] - iy, d = std::hypot(dx, dy);
      const double u = 5 * std::exp(-d / 2.5);
      vx[i] = d > 0 ? u * dx / d : u;
      vy[i] = d > 0 ? u * dy / d : 0;
      stress[4 * i + 0] = -60 * std::exp(-d / 4) + 0.3 * stress0[i];
      stress[4 * i + 1] = 30 * std::sin(0.7 * x[i]) * std::exp(-d / 6);
      stress[4 * i + 2] = 30 * std::cos(0.5 * y[i]) * std::exp(-d / 6);
      stress[4 * i + 3] = -40 * std::exp(-d / 4) + 0.3 * stress0[i];
    }
    // The three particles nearest the impact (the impacted one included)
    // are detached.
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const double da = std::hypot(x[a] - ix, y[a] - iy), db = std::hypot(x[b] - ix, y[b] - iy);
      return da < db || (da == db && a < b);
    });
    std::vector<bool> detached(n, false);
    for (int k = 0; k < 3; ++k) detached[order[std::size_t(k)]] = true;
    coordination.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        if (detached[i] || detached[j]) continue;
        if (std::hypot(x[j] - x[i], y[j] - y[i]) > 2.1) continue;
        std::uint32_t flags = 0;
        if ((i + 2 * j) % 7 == 0) flags |= kContactSliding;
        if ((3 * i + j) % 11 == 0) flags |= kContactRolling;
        contacts.push_back({std::int32_t(i), std::int32_t(j), flags});
        ++coordination[i], ++coordination[j];
      }
  }

  std::size_t size() const { return x.size(); }

  LayerInputs inputs() const {
    LayerInputs in;
    in.x = x, in.y = y, in.radius = r, in.vx = vx, in.vy = vy;
    in.stress0 = stress0, in.stress = stress, in.contacts = contacts;
    in.coordination = coordination;
    const double ix = x[std::size_t(impacted)], iy = y[std::size_t(impacted)];
    // Toward the centre of the packing (the origin).
    in.impact = ImpactMark{impacted, -ix, -iy};
    in.tau = 2.92e-3;
    in.v0 = 1;
    return in;
  }
};

inline LayerOptions small_options() {
  LayerOptions o;
  o.width = 320;
  o.height = 240;
  return o;
}

// Golden images: a rendered image matches tests/golden/<name>.png when at
// least 99.9% of its pixels have every channel within 2/255 of the golden
// (llvmpipe's anti-aliased edges may move by a level between Mesa versions;
// a real change of a layer alters far more than 0.1% of the pixels).
// RUBBLE_UPDATE_GOLDEN=1 rewrites the goldens instead of comparing. On a
// mismatch the rendered image and an 8x amplified difference image are
// written to <build>/golden-failures/ and their paths printed.
inline void expect_golden(const Image& image, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path golden = fs::path(RUBBLE_SOURCE_DIR) / "tests" / "golden" / (name + ".png");
  const char* update = std::getenv("RUBBLE_UPDATE_GOLDEN");
  if (update && std::string(update) == "1") {
    write_png(image, golden.string());
    std::printf("updated %s\n", golden.string().c_str());
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << "missing golden " << golden
                                  << " (regenerate with RUBBLE_UPDATE_GOLDEN=1)";
  const Image expected = read_png(golden.string());
  const ImageDiff d = compare_images(image, expected, 2);
  const bool ok = d.same_size && d.fraction_within >= 0.999;
  if (!ok) {
    const fs::path dir = fs::path(RUBBLE_BINARY_DIR) / "golden-failures";
    fs::create_directories(dir);
    const fs::path got = dir / (name + ".png");
    write_png(image, got.string());
    std::string diff_note = "(sizes differ)";
    if (d.same_size) {
      const fs::path diff = dir / (name + ".diff.png");
      write_png(d.diff, diff.string());
      diff_note = diff.string();
    }
    ADD_FAILURE() << "golden " << name << ": " << 100 * d.fraction_within
                  << "% of pixels within 2/255 (need 99.9%), max channel diff "
                  << d.max_channel_diff << ", PSNR " << d.psnr_db << " dB\n  rendered: " << got
                  << "\n  diff:     " << diff_note << "\n  golden:   " << golden;
  }
}

}  // namespace rubble::render::testing
