// record_layout.hpp — the per-frame particle arrays of a record, shared by
// the writer, the reader and the XDMF sidecar (engine-internal).
#pragma once

#include <span>
#include <vector>

#include "rubble/record.hpp"
#include "rubble/world.hpp"

namespace rubble::io {

// One (F, N) float64 dataset of /frames, the state it is taken from and the
// RecordFrame field it is read into.
struct FrameArray {
  const char* name;  // short name (XDMF attribute name)
  const char* path;  // dataset path
  const char* unit;
  std::span<const double> StateView::*view;
  std::vector<double> RecordFrame::*frame;
};

inline constexpr FrameArray kFrameArrays[] = {
    {"x", "/frames/x", "m", &StateView::x, &RecordFrame::x},
    {"y", "/frames/y", "m", &StateView::y, &RecordFrame::y},
    {"vx", "/frames/vx", "m/s", &StateView::vx, &RecordFrame::vx},
    {"vy", "/frames/vy", "m/s", &StateView::vy, &RecordFrame::vy},
    {"angle", "/frames/angle", "rad", &StateView::angle, &RecordFrame::angle},
    {"omega", "/frames/omega", "rad/s", &StateView::omega, &RecordFrame::omega},
    {"fx", "/frames/fx", "N", &StateView::fx, &RecordFrame::fx},
    {"fy", "/frames/fy", "N", &StateView::fy, &RecordFrame::fy},
    {"torque", "/frames/torque", "N m", &StateView::torque, &RecordFrame::torque},
};

// Root attributes holding RecordMeta::extra are named "extra.<key>".
// Dataset "/frames_flushed", one int64: frames completely on disk (see the
// writer). Records written before it kept the count as a root
// attribute of the same name, which readers still accept.
inline constexpr const char* kFramesFlushed = "/frames_flushed";
inline constexpr const char* kFramesFlushedAttr = "frames_flushed";
inline constexpr const char* kExtraPrefix = "extra.";

}  // namespace rubble::io
