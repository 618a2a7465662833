// files.cpp — rubble's files in Python: records (frames as numpy arrays),
// checkpoints and aggregates, running a scenario, `rubble analyze` and
// rendering a record's frame to an image.
#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <stdlib.h>

#include <filesystem>
#include <memory>
#include <string>

#include "bind.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/record_analysis.hpp"
#include "rubble/render/image.hpp"
#include "rubble/render/record_render.hpp"
#include "rubble/runner.hpp"
#include "rubble/scenario.hpp"
#include "rubble/units.hpp"

namespace rubble::py {

namespace {

pyb::dict units_dict(const Units& u) {
  pyb::dict d;
  d["l0"] = u.l0;
  d["g_bar"] = u.g_bar;
  d["t0"] = u.t0;
  d["v0"] = u.v0;
  d["sigma0"] = u.sigma0;
  d["m_bar"] = u.m_bar;
  return d;
}

// Frame k of a record (negative k counts from the end); IndexError outside.
int frame_index(const RecordReader& r, int k) {
  const int n = r.frame_count();
  const int i = k < 0 ? k + n : k;
  if (i < 0 || i >= n) {
    throw pyb::index_error("frame " + std::to_string(k) + " out of range: " + r.path() + " holds " +
                           std::to_string(n) + " frames");
  }
  return i;
}

pyb::dict frame_dict(const RecordFrame& f) {
  pyb::dict d;
  d["step"] = f.step;
  d["time"] = f.time;
  d["x"] = copy_of(f.x);
  d["y"] = copy_of(f.y);
  d["vx"] = copy_of(f.vx);
  d["vy"] = copy_of(f.vy);
  d["angle"] = copy_of(f.angle);
  d["omega"] = copy_of(f.omega);
  d["fx"] = copy_of(f.fx);
  d["fy"] = copy_of(f.fy);
  d["torque"] = copy_of(f.torque);
  if (!f.contacts.empty()) d["contacts"] = contacts_array(f.contacts);
  if (!f.stress.empty()) d["stress"] = copy_of(f.stress, 4);
  if (!f.coordination.empty()) d["coordination"] = copy_of(f.coordination);
  return d;
}

PyWorld held(World&& w) {
  return PyWorld{std::make_shared<World>(std::move(w))};
}

// A fresh folder under the system's temporary directory.
std::filesystem::path temp_folder() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "rubble-py-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw Error(tmpl + ": cannot create a temporary folder");
  return tmpl;
}

pyb::array render_frame(const std::string& record, int frame,
                        const std::vector<std::string>& layers, int width, int height,
                        double u_threshold) {
  const RecordReader rec(record);
  const int k = frame_index(rec, frame);
  render::RenderJob job;
  job.name = "frame";
  job.layers = layers;
  job.frames = {k};
  job.movie = false;
  job.width = width;
  job.height = height;
  job.u_threshold = u_threshold;
  const std::filesystem::path dir = temp_folder();
  render::Image img;
  try {
    pyb::gil_scoped_release unlocked;
    const render::RenderOutputs out = render::render_record(record, job, dir.string());
    if (out.pngs.size() != 1) throw Error(record + ": frame " + std::to_string(k) + " not drawn");
    img = render::read_png(out.pngs[0]);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    throw;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  pyb::array_t<std::uint8_t> a({img.height, img.width, 4});
  std::copy(img.rgba.begin(), img.rgba.end(), a.mutable_data());
  return a;
}

}  // namespace

void bind_files(pyb::module_& m) {
  using Reader = std::shared_ptr<RecordReader>;
  pyb::class_<RecordReader, Reader>(m, "Record", R"(An HDF5 record written by `rubble run`.

  rec = rubble.Record("out/run/record.h5")
  len(rec), rec.times(), rec.statics["radius"]
  f = rec.frame(-1)            # dict of numpy arrays; IndexError outside the record
  f["contacts"]["fn"]          # structured array (when recorded))")
      .def(pyb::init([](const std::string& path) { return std::make_shared<RecordReader>(path); }),
           pyb::arg("path"))
      .def("__len__", &RecordReader::frame_count)
      .def_property_readonly("frame_count", &RecordReader::frame_count)
      .def_property_readonly("path", &RecordReader::path)
      .def(
          "frame",
          [](const RecordReader& r, int k) { return frame_dict(r.frame(frame_index(r, k))); },
          pyb::arg("k"), "Frame k as a dict of arrays (negative k counts from the end).")
      .def("__getitem__",
           [](const RecordReader& r, int k) { return frame_dict(r.frame(frame_index(r, k))); })
      .def("times", [](const RecordReader& r) { return copy_of(r.times()); })
      .def("steps", [](const RecordReader& r) { return copy_of(r.steps()); })
      .def_property_readonly("statics",
                             [](const RecordReader& r) {
                               pyb::dict d;
                               d["radius"] = copy_of(r.statics().radius);
                               d["mass"] = copy_of(r.statics().mass);
                               d["inertia"] = copy_of(r.statics().inertia);
                               d["material"] = copy_of(r.statics().material);
                               return d;
                             })
      .def_property_readonly("fields",
                             [](const RecordReader& r) {
                               pyb::dict d;
                               d["contacts"] = r.fields().contacts;
                               d["stress"] = r.fields().stress;
                               d["coordination"] = r.fields().coordination;
                               return d;
                             })
      .def_property_readonly("meta",
                             [](const RecordReader& r) {
                               const RecordMeta& mt = r.meta();
                               pyb::dict d;
                               d["scenario_name"] = mt.scenario_name;
                               d["scenario_path"] = mt.scenario_path;
                               d["scenario_text"] = mt.scenario_text;
                               d["seed"] = mt.seed;
                               d["engine_version"] = mt.engine_version;
                               d["git_revision"] = mt.git_revision;
                               d["definition"] = mt.world;
                               d["units"] = units_dict(mt.units);
                               d["extra"] = mt.extra;
                               return d;
                             })
      .def_property_readonly("has_checkpoint", &RecordReader::has_checkpoint)
      .def(
          "load_checkpoint",
          [](const RecordReader& r, int threads) { return held(r.load_checkpoint(threads)); },
          pyb::arg("threads") = 0, "The world stored in the record's checkpoint.");

  m.def(
      "load_checkpoint",
      [](const std::string& path, int threads) { return held(load_checkpoint(path, threads)); },
      pyb::arg("path"), pyb::arg("threads") = 0,
      "A World from a checkpoint file, an aggregate (rubble form) or a record's checkpoint.");
  m.def(
      "save_checkpoint",
      [](const PyWorld& w, const std::string& path, bool overwrite) {
        save_checkpoint(*w, path, overwrite);
      },
      pyb::arg("world"), pyb::arg("path"), pyb::arg("overwrite") = false);
  m.def(
      "units",
      [](const PyWorld& pw) {
        const StateView v = pw.w->state();
        return units_dict(
            compute_units(v.x, v.y, v.radius, v.mass, pw.w->def().gravitational_constant));
      },
      pyb::arg("world"),
      "The paper's nondimensional units (Sec. 3.1) of the world's current configuration: "
      "l0, g_bar, t0, v0, sigma0, m_bar.");
  m.def(
      "write_xdmf",
      [](const std::string& record, const std::string& xmf) { write_xdmf(record, xmf); },
      pyb::arg("record"), pyb::arg("xmf"));

  m.def(
      "run_scenario",
      [](const std::string& scenario, const std::string& out_dir, bool overwrite, int threads,
         std::int64_t max_steps,
         const std::function<void(std::int64_t, std::int64_t, double)>& progress,
         const std::function<void(const std::string&)>& log) {
        const Scenario sc = load_scenario(scenario);
        RunOptions o;
        o.out_dir = out_dir;
        o.overwrite = overwrite;
        o.threads = threads;
        o.max_steps = max_steps;
        // The callbacks run Python: take the interpreter lock for them.
        if (progress) {
          o.progress = [&progress](std::int64_t s, std::int64_t total, double t) {
            pyb::gil_scoped_acquire locked;
            progress(s, total, t);
          };
        }
        if (log) {
          o.log = [&log](const std::string& line) {
            pyb::gil_scoped_acquire locked;
            log(line);
          };
        }
        RunResult r;
        {
          pyb::gil_scoped_release unlocked;
          r = run_scenario(sc, o);
        }
        pyb::dict d;
        d["record"] = r.record_path;
        d["xmf"] = r.xmf_path;
        d["steps"] = r.steps;
        d["wall_seconds"] = r.wall_seconds;
        d["state_hash"] = r.state_hash;
        d["dt"] = r.plan.dt;
        d["total_steps"] = r.plan.total_steps;
        d["threads"] = r.plan.threads;
        d["units"] = units_dict(r.plan.units);
        return d;
      },
      pyb::arg("scenario"), pyb::arg("out_dir"), pyb::arg("overwrite") = false,
      pyb::arg("threads") = 0, pyb::arg("max_steps") = -1, pyb::arg("progress") = nullptr,
      pyb::arg("log") = nullptr,
      "Runs a scenario file into out_dir/record.h5 (+ record.xmf). progress(step, total, "
      "seconds) and log(line) are called from the run; an exception in them stops it.");

  m.def(
      "_analyze_json",
      [](const std::string& record, const std::string& out, double alpha, double u_threshold,
         double chain_fraction, double s1, double s2, double window_t0, double bin_width,
         double trace_threshold, int histogram_bins, int impact_particle,
         const std::vector<double>& impact_direction, double u_impact) {
        RecordAnalysisOptions o;
        o.alpha = alpha;
        o.u_threshold = u_threshold;
        o.chain_fraction = chain_fraction;
        o.s1 = s1;
        o.s2 = s2;
        o.window_t0 = window_t0;
        o.bin_width = bin_width;
        o.trace_threshold = trace_threshold;
        o.histogram_bins = histogram_bins;
        o.impact_particle = impact_particle;
        if (!impact_direction.empty() && impact_direction.size() != 2) {
          throw pyb::value_error("impact_direction: expected (x, y)");
        }
        o.impact_direction = impact_direction;
        o.u_impact = u_impact;
        pyb::gil_scoped_release unlocked;
        const RecordAnalysis a = analyze_record(record, o);
        write_analysis(a, out);
        return analysis_json(a.summary);
      },
      pyb::arg("record"), pyb::arg("out"), pyb::arg("alpha"), pyb::arg("u_threshold"),
      pyb::arg("chain_fraction"), pyb::arg("s1"), pyb::arg("s2"), pyb::arg("window_t0"),
      pyb::arg("bin_width"), pyb::arg("trace_threshold"), pyb::arg("histogram_bins"),
      pyb::arg("impact_particle"), pyb::arg("impact_direction"), pyb::arg("u_impact"));

  m.def("render_frame", &render_frame, pyb::arg("record"), pyb::arg("frame"),
        pyb::arg("layers") = std::vector<std::string>{"stress0", "speed"}, pyb::arg("width") = 960,
        pyb::arg("height") = 540, pyb::arg("u_threshold") = 0.01,
        "Frame `frame` of a record drawn with the layered renderer: (height, width, 4) uint8 "
        "RGBA, rows top to bottom.");
}

}  // namespace rubble::py
