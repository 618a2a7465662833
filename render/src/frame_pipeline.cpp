// frame_pipeline.cpp — draw, png and movie stages on their own threads.
//
// One mutex and one condition variable guard all queues: there are three
// worker threads and a frame takes tens of milliseconds, so contention is
// negligible and one lock keeps the hand-offs easy to check.
#include "rubble/render/frame_pipeline.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <future>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "rubble/error.hpp"
#include "rubble/render/renderer.hpp"

namespace rubble::render {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

struct FramePipeline::Impl {
  struct Job {
    Scene scene;
    std::string png;
    bool movie = false;
  };
  struct Slot {
    Image image;
    std::string png;
    int pending = 0;  // stages (png, movie) still to use the image
  };

  PipelineOptions opt;
  VideoWriter video;
  std::mutex mu;
  std::condition_variable cv;
  std::deque<Job> scenes;
  std::vector<Slot> slots;
  std::deque<int> free_slots, png_queue, movie_queue;
  bool closing = false;    // finish() called: no more scenes
  bool drawn_all = false;  // the draw stage has handed on its last frame
  bool stop = false;       // an error, or the pipeline is abandoned
  std::exception_ptr error;
  PipelineTimes times;
  std::thread draw_thread, movie_thread;
  std::vector<std::thread> png_threads;

  // Records the first error and stops every stage.
  void fail(const char* stage) {
    std::string what = "unknown error";
    try {
      throw;
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    const std::lock_guard lock(mu);
    if (!error) error = std::make_exception_ptr(Error(std::string(stage) + ": " + what));
    stop = true;
    cv.notify_all();
  }

  // Called with mu held: one stage is done with the slot's image.
  void release(int slot) {
    if (--slots[std::size_t(slot)].pending == 0) free_slots.push_back(slot);
    cv.notify_all();
  }

  void draw_loop(std::promise<void>& ready) {
    std::optional<Renderer> renderer;
    try {
      renderer.emplace(opt.width, opt.height);
    } catch (...) {
      ready.set_exception(std::current_exception());
      return;
    }
    ready.set_value();
    try {
      while (true) {
        std::unique_lock lock(mu);
        cv.wait(lock, [&] { return stop || !scenes.empty() || closing; });
        if (stop) return;
        if (scenes.empty()) {
          drawn_all = true;
          cv.notify_all();
          return;
        }
        cv.wait(lock, [&] { return stop || !free_slots.empty(); });
        if (stop) return;
        Job job = std::move(scenes.front());
        scenes.pop_front();
        const int slot = free_slots.front();
        free_slots.pop_front();
        cv.notify_all();
        lock.unlock();

        const auto t0 = std::chrono::steady_clock::now();
        Slot& s = slots[std::size_t(slot)];
        renderer->render(job.scene, s.image);
        const double dt = seconds_since(t0);

        lock.lock();
        times.draw += dt;
        ++times.frames;
        s.png = std::move(job.png);
        const bool to_movie = job.movie && video.is_open();
        s.pending = int(!s.png.empty()) + int(to_movie);
        if (!s.png.empty()) png_queue.push_back(slot);
        if (to_movie) movie_queue.push_back(slot);
        if (s.pending == 0) free_slots.push_back(slot);
        cv.notify_all();
      }
    } catch (...) {
      fail("draw");
    }
  }

  // The png and movie stages: take slots from `queue` in order until the
  // draw stage is done and the queue is empty.
  template <class Work>
  void consume(std::deque<int>& queue, double PipelineTimes::*busy, const char* stage, Work work) {
    try {
      while (true) {
        std::unique_lock lock(mu);
        cv.wait(lock, [&] { return stop || !queue.empty() || drawn_all; });
        if (stop || queue.empty()) return;
        const int slot = queue.front();
        queue.pop_front();
        lock.unlock();
        const auto t0 = std::chrono::steady_clock::now();
        work(slots[std::size_t(slot)]);
        const double dt = seconds_since(t0);
        lock.lock();
        times.*busy += dt;
        release(slot);
      }
    } catch (...) {
      fail(stage);
    }
  }

  void join() {
    for (std::thread* t : {&draw_thread, &movie_thread}) {
      if (t->joinable()) t->join();
    }
    for (std::thread& t : png_threads) {
      if (t.joinable()) t.join();
    }
  }

  void abandon() {
    {
      const std::lock_guard lock(mu);
      stop = true;
      cv.notify_all();
    }
    join();
    video.abandon();
  }
};

FramePipeline::FramePipeline(const PipelineOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = options;
  if (!m.opt.png_writer) m.opt.png_writer = write_png;
  if (m.opt.queue < 1 || m.opt.frames < 1 || m.opt.png_threads < 1)
    throw Error("frame pipeline: queue, frames and png_threads must be >= 1");
  m.slots.resize(std::size_t(m.opt.frames));
  for (int k = 0; k < m.opt.frames; ++k) m.free_slots.push_back(k);
  // The renderer first: a size beyond the GL limit fails before the movie
  // file is created.
  std::promise<void> ready;
  std::future<void> started = ready.get_future();
  m.draw_thread = std::thread([&m, &ready] { m.draw_loop(ready); });
  try {
    started.get();
    if (!m.opt.movie.empty())
      m.video.open(m.opt.movie, m.opt.width, m.opt.height, m.opt.fps, m.opt.video);
  } catch (...) {
    m.abandon();
    throw;
  }
  for (int k = 0; k < m.opt.png_threads; ++k) {
    m.png_threads.emplace_back([&m] {
      m.consume(m.png_queue, &PipelineTimes::png, "png", [&m](Impl::Slot& s) {
        m.opt.png_writer(s.image, s.png, m.opt.png);
        const std::lock_guard lock(m.mu);
        ++m.times.pngs;
      });
    });
  }
  m.movie_thread = std::thread([&m] {
    m.consume(m.movie_queue, &PipelineTimes::movie, "movie",
              [&m](Impl::Slot& s) { m.video.add(s.image); });
  });
}

FramePipeline::~FramePipeline() {
  impl_->abandon();
}

void FramePipeline::submit(Scene scene, std::string png, bool to_movie) {
  Impl& m = *impl_;
  std::unique_lock lock(m.mu);
  if (m.closing) throw Error("frame pipeline: submit() after finish()");
  m.cv.wait(lock, [&] { return m.stop || int(m.scenes.size()) < m.opt.queue; });
  if (m.error || m.stop) {
    // Let the other stages settle first: a PNG that a writer took before
    // the failure is complete on disk when the caller sees the error (and
    // the unfinished movie is gone).
    const std::exception_ptr error = m.error;
    lock.unlock();
    m.abandon();
    if (error) std::rethrow_exception(error);
    throw Error("frame pipeline: stopped");
  }
  m.scenes.push_back({std::move(scene), std::move(png), to_movie});
  m.cv.notify_all();
}

void FramePipeline::finish() {
  Impl& m = *impl_;
  {
    const std::lock_guard lock(m.mu);
    m.closing = true;
    m.cv.notify_all();
  }
  m.join();
  if (m.error) {
    m.video.abandon();
    std::rethrow_exception(m.error);
  }
  if (m.video.is_open()) m.video.close();
}

PipelineTimes FramePipeline::times() const {
  const std::lock_guard lock(impl_->mu);
  return impl_->times;
}

}  // namespace rubble::render
