// record_render.hpp — renders frames and movies of an HDF5 record with the
// layered renderer, from the record alone (no re-simulation).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rubble/analysis.hpp"
#include "rubble/record.hpp"
#include "rubble/runner.hpp"
#include "rubble/units.hpp"

namespace rubble::render {

// Where a render's frames come from: a record, or a run as it steps.
struct RenderSource {
  std::string label;  // the record's path (or the run's), for messages
  Units units;
  std::optional<int> impact_target;
  double impact_dx = 1, impact_dy = 0;
  std::vector<double> radius, inertia;  // (N) statics
  bool contacts = false;                // frames carry their contacts
  std::vector<double> frame_taus;       // tau of every frame the source will give
};
RenderSource render_source_of(const RecordReader& rec);
// The source of a run that is stepping: its frames are those of the plan
// (steps 0, every, 2 every, ... and the last step).
RenderSource render_source_of(const RunPlan& plan, const World& world, const Scenario& scenario);

// The movie has every frame; PNGs are written for the frames nearest `taus`,
// or the given `frames`, or every `png_every`-th frame (frame 0 included).
struct RenderJob {
  std::string name = "frames";  // output stem
  std::vector<std::string> layers{"stress0", "speed"};
  std::vector<double> taus;  // PNGs of the frames nearest these tau
  std::vector<int> frames;   // or of these frame indices (used if non-empty)
  int png_every = 1;         // else of every png_every-th frame
  bool png = true, movie = true;
  int width = 1920, height = 1080, fps = 30;
  double u_threshold = 0.01;  // speed layer threshold (v0 units)
  double stress0_weak = 0, stress0_strong = -100;
  // Replace existing NAME_NNNN.png / NAME.mp4; else FrameRender refuses,
  // naming the first, before it writes anything.
  bool overwrite = false;
};

// The job a scenario's [[render]] table asks for.
RenderJob render_job_of(const RenderSpec& spec);

struct RenderOutputs {
  std::vector<std::string> pngs;
  std::string movie;
  int frames = 0;
  double seconds = 0;
};

// Renders frames as they arrive, through a FramePipeline (drawing and
// encoding on worker threads while the caller reads or steps the next frame).
class FrameRender {
 public:
  // `first` is frame 0, the pre-impact state (stress0, chains, failures and
  // scattered particles are measured against it); it is not rendered here.
  FrameRender(const RenderJob& job, RenderSource source, const RecordFrame& first,
              const std::string& out_dir);
  ~FrameRender();
  // Whether frame `index` is drawn (movie, or a PNG asked for).
  bool wanted(int index) const;
  // Renders frame `index` if wanted; frames come in increasing order.
  void add(int index, const RecordFrame& f);
  // Waits for the pipeline; throws its first error.
  RenderOutputs finish();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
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

}  // namespace rubble::render
