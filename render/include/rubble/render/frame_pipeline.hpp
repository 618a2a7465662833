// rubble/render/frame_pipeline.hpp — scenes in, PNG files and an MP4 out,
// with drawing and encoding on worker threads.
//
// Stages, each on its own thread, joined by bounded queues:
//   caller:  builds a Scene and submit()s it (blocks while `queue` scenes
//            wait to be drawn);
//   draw:    the Renderer (its OSMesa context lives on this thread) draws
//            into one of `frames` pooled images (blocks while all are in use;
//            OSMesa renders into the image itself, so reading back is free);
//   png:     writes the frames that asked for a PNG (write_png, fast
//            settings, RGB), on `png_threads` threads (each file is written
//            whole by one thread; files may complete out of order);
//   movie:   converts to yuv420p and encodes (VideoWriter; x264 runs its own
//            threads).
// An image returns to the pool when both the png and the movie stage are
// done with it. Each stage takes frames in submission order, so the movie's
// frames are in order and the pixels are those Renderer::render draws.
// PNG compression is the costliest stage (~36 ms of CPU per 1080p frame
// against ~30 ms for drawing and encoding together), hence two threads.
//
// Errors: the first exception of any stage stops the pipeline; submit() and
// finish() rethrow it (prefixed with the stage), once the other stages have
// stopped: PNGs that a writer took before it are complete and stay;
// the movie, unfinished, is removed (VideoWriter writes PATH.partial and
// renames it only when complete).
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "rubble/render/image.hpp"
#include "rubble/render/scene.hpp"
#include "rubble/render/video.hpp"

namespace rubble::render {

struct PipelineOptions {
  int width = 1920, height = 1080;
  std::string movie;  // MP4 path; empty = no movie
  int fps = 30;
  VideoOptions video;
  PngOptions png;
  int queue = 2;        // scenes waiting to be drawn
  int frames = 4;       // pooled images (drawn frames waiting for png / movie)
  int png_threads = 2;  // PNG writers
  // Writes one PNG; write_png by default (tests put a failing writer here).
  std::function<void(const Image&, const std::string&, const PngOptions&)> png_writer;
};

// Busy time of each stage (seconds of wall time spent working, not
// waiting), for benchmarks and progress reports.
struct PipelineTimes {
  double draw = 0, png = 0, movie = 0;
  int frames = 0, pngs = 0;
};

class FramePipeline {
 public:
  // Starts the threads, creates the renderer and opens the movie; throws
  // rubble::Error (e.g. a size beyond the GL context's limit, an unwritable
  // movie path) before any frame is taken.
  explicit FramePipeline(const PipelineOptions& options);
  // Without finish(): stops the threads and removes the unfinished movie.
  ~FramePipeline();
  FramePipeline(const FramePipeline&) = delete;
  FramePipeline& operator=(const FramePipeline&) = delete;

  // Queues a scene of the pipeline's size; `png` is the PNG path for this
  // frame or empty for none. `to_movie` false keeps it out of the movie.
  void submit(Scene scene, std::string png = {}, bool to_movie = true);
  // Waits for every queued frame, finishes the movie (rename from .partial).
  void finish();

  PipelineTimes times() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rubble::render
