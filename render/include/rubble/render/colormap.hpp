// rubble/render/colormap.hpp — the colour maps of the paper's figures and
// value-to-[0,1] scales (linear or logarithmic, clamped).
#pragma once

#include <string>

#include "rubble/render/scene.hpp"

namespace rubble::render {

enum class Colormap {
  Gray,          // black -> white (Tr(sigma0), dynamic Tr(sigma))
  BlueRed,       // blue -> cyan -> green -> yellow -> red, hue 240..0 deg (speed)
  PurpleYellow,  // plasma-like purple -> magenta -> orange -> yellow (|sigma12|)
};

// Colour of t in [0, 1] (t outside is clamped; NaN maps to 0), opaque.
Rgba sample(Colormap map, double t);

// Maps values to [0, 1]: lo -> 0, hi -> 1 (lo > hi is allowed and reverses the
// direction, e.g. Tr(sigma0) from 0 (weak, black) to -100 (strong, white)).
// With log = true, the map is linear in log10(|v|); lo and hi must then have
// the same sign and be non-zero.
struct Scale {
  double lo = 0, hi = 1;
  bool log = false;
  // Position of v in [0, 1], clamped (values beyond the range saturate).
  double operator()(double v) const;
};

}  // namespace rubble::render
