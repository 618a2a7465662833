// cmd_render.cpp — `rubble render`: frames and movies from a record alone.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "output_folder.hpp"
#include "rubble/console/validate.hpp"
#include "rubble/error.hpp"
#include "rubble/folder_lock.hpp"
#include "rubble/render/layers.hpp"
#include "rubble/render/record_render.hpp"

namespace rubble::cli {

namespace {

// A list longer than any record would hold is a typo, not a request.
constexpr int kMaxFrames = 10'000'000;

std::vector<int> parse_frames(const std::string& text) {
  // "0,5,10" or "0-20" or "all" (empty result = all)
  std::vector<int> out;
  if (text.empty() || text == "all") return out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto dash = item.find('-');
    try {
      std::size_t used = 0;
      if (dash != std::string::npos && dash > 0) {
        const std::string sa = item.substr(0, dash), sb = item.substr(dash + 1);
        const int a = std::stoi(sa, &used);
        if (used != sa.size()) throw std::invalid_argument(sa);
        const int b = std::stoi(sb, &used);
        if (used != sb.size()) throw std::invalid_argument(sb);
        if (a < 0 || b < a) {
          throw Error("--frames " + text + ": the range " + item +
                      " is empty or negative (write FIRST-LAST with 0 <= FIRST <= LAST)");
        }
        if (b - a >= kMaxFrames || out.size() + static_cast<std::size_t>(b - a) >= kMaxFrames) {
          throw Error("--frames " + text + ": more than " + std::to_string(kMaxFrames) + " frames");
        }
        for (int k = a; k <= b; ++k) out.push_back(k);
      } else {
        const int k = std::stoi(item, &used);
        if (used != item.size()) throw std::invalid_argument(item);
        if (k < 0) throw Error("--frames " + text + ": frame " + item + " is negative");
        out.push_back(k);
      }
    } catch (const Error&) {
      throw;
    } catch (const std::exception&) {
      throw Error("--frames " + text + ": expected e.g. 0,5,10 or 0-20 or all");
    }
  }
  return out;
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "render", "Render frames (PNG) and a movie (MP4) from a record, without re-simulating");
  cmd->footer("Layers (composited in the order given):\n" + render::layer_help());
  struct Options {
    std::string record, out, layers = "stress0,speed", frames, size = "1920x1080", name = "frames";
    std::vector<double> taus;
    bool no_movie = false, no_png = false, force = false;
    int fps = 30, png_every = 1;
    double u_threshold = 0.01;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("record", opt->record, "Record file (.h5)")->required();
  cmd->add_option("--layers", opt->layers, "Comma-separated layer list")->capture_default_str();
  cmd->add_option("--frames", opt->frames,
                  "PNGs of these frames: 0,5,10 or 0-20 or all (default); the movie has all");
  cmd->add_option("--taus", opt->taus, "PNGs of the frames nearest these tau values")
      ->check(console::number_in(0, 1e300));
  cmd->add_option("--png-every", opt->png_every, "PNGs of every K-th frame (frame 0 first)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("-o,--out", opt->out,
                  "Output folder (default: out/render/<file stem>; for DIR/record.h5: "
                  "out/render/DIR)");
  cmd->add_option("--size", opt->size, "Image size WxH")->capture_default_str();
  cmd->add_option("--name", opt->name, "Output stem: NAME_NNNN.png, NAME.mp4")
      ->capture_default_str();
  cmd->add_option("--fps", opt->fps, "Movie frame rate")
      ->check(console::integer_in(1, 240))
      ->capture_default_str();
  cmd->add_option("--u-threshold", opt->u_threshold, "Speed layer: transparent below (v0 units)")
      ->capture_default_str();
  cmd->add_flag("--no-movie", opt->no_movie, "Write PNG frames only");
  cmd->add_flag("--no-png", opt->no_png, "Write the movie only");
  cmd->add_flag("--force", opt->force, "Replace existing PNGs and movie of the same name");
  cmd->callback([opt] {
    render::RenderJob job;
    job.name = opt->name;
    job.layers = render::parse_layer_list(opt->layers);
    job.frames = parse_frames(opt->frames);
    job.taus = opt->taus;
    job.png_every = opt->png_every;
    job.movie = !opt->no_movie;
    job.png = !opt->no_png;
    job.fps = opt->fps;
    job.u_threshold = opt->u_threshold;
    job.overwrite = opt->force;
    if (std::sscanf(opt->size.c_str(), "%dx%d", &job.width, &job.height) != 2) {
      throw Error("--size " + opt->size + ": expected WxH, e.g. 1920x1080");
    }
    if (job.width < 16 || job.height < 16 || job.width > 8192 || job.height > 8192) {
      throw Error("--size " + opt->size + ": width and height must be in 16..8192");
    }
    if (!std::filesystem::exists(opt->record)) throw Error(opt->record + ": no such file");
    const std::string dir =
        opt->out.empty() ? default_output_folder(opt->record, "render") : opt->out;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error(dir + ": cannot create output folder: " + ec.message());
    const FolderLock lock(dir);  // one writer per folder
    const render::RenderOutputs o =
        render::render_record_with_progress("render", opt->record, job, dir);
    if (!o.pngs.empty())
      std::printf("frames: %s ... (%zu PNG)\n", o.pngs.front().c_str(), o.pngs.size());
    if (!o.movie.empty()) std::printf("movie:  %s\n", o.movie.c_str());
  });
}

}  // namespace rubble::cli
