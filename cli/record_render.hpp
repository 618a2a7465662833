// record_render.hpp — renders frames and movies of an HDF5 record with the
// layered renderer, from the record alone (no re-simulation).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "rubble/analysis.hpp"
#include "rubble/record.hpp"

namespace rubble::cli {

// A frame's particle stress tensors (N x 4, sigma~) times `scale`: the ones
// the record stored, or computed from the frame's contacts (quadrons and
// eq. 3) when it did not. Throws rubble::Error if it has neither.
void record_frame_stress(const RecordReader& rec, const RecordFrame& f, double scale,
                         QuadronTessellation& scratch, std::vector<double>& out);

struct RenderJob {
  std::string name = "frames";  // output stem
  std::vector<std::string> layers{"stress0", "speed"};
  std::vector<double> taus;  // frames nearest these tau; empty = all frames
  std::vector<int> frames;   // or these frame indices (used if non-empty)
  bool png = true, movie = true;
  int width = 1920, height = 1080, fps = 30;
  double u_threshold = 0.01;  // speed layer threshold (v0 units)
  double stress0_weak = 0, stress0_strong = -100;
};

struct RenderOutputs {
  std::vector<std::string> pngs;
  std::string movie;
  int frames = 0;
  double seconds = 0;
};

// Renders `job` from the record into out_dir. progress(k, total) after each
// frame. Throws rubble::Error naming the layer and the missing field.
RenderOutputs render_record(const std::string& record_path, const RenderJob& job,
                            const std::string& out_dir,
                            const std::function<void(int, int)>& progress = {});

// render_record with a frame-counting progress display labelled `label` on
// stderr, ended by "LABEL: N frames in S s".
RenderOutputs render_record_with_progress(const std::string& label, const std::string& record_path,
                                          const RenderJob& job, const std::string& out_dir);

}  // namespace rubble::cli
