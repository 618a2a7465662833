// accuracy_report.cpp — the rows of `rubble bench accuracy` as a
// table, JSON lines, a CSV file and the error-against-cost plot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "accuracy_bench.hpp"
#include "rubble/error.hpp"
#include "rubble/render/image.hpp"
#include "rubble/render/plot.hpp"
#include "rubble/render/renderer.hpp"

namespace rubble::bench::accuracy {

void print_header(bool formation_group) {
  if (!formation_group) {
    std::printf("%-18s %-30s %7s %7s %6s %8s %8s %10s %10s %10s %10s %10s %5s\n", "knob", "value",
                "steps/tc", "steps", "grav", "ms/step", "speedup", "pos_rms[d]", "vel_rel",
                "D_maxdev", "eta_dev", "energy_rel", "load");
  } else {
    std::printf("%-20s %-18s %9s %9s %8s %8s %8s %8s %8s %5s\n", "knob", "value", "steps", "time_s",
                "ms/step", "speedup", "filling", "Z", "dZ", "load");
  }
}

void print_row(const Row& r) {
  const Setting& s = r.setting;
  if (!r.ok) {
    std::printf("%-18s %-30s failed: %s\n", s.knob.c_str(), s.value.c_str(), r.error.c_str());
  } else if (s.group == "impact") {
    std::printf(
        "%-18s %-30s %7.1f %7lld %6lld %8.4f %8.2f %10.3g %10.3g %10.3g %10.3g %10.3g %5.1f\n",
        s.knob.c_str(), s.value.c_str(), r.steps_per_collision, static_cast<long long>(r.steps),
        static_cast<long long>(r.gravity_evaluations), r.ms_per_step, r.speedup, r.err.pos_rms_err,
        r.err.vel_rel_err, r.err.D_max_dev, r.err.eta_dev, r.err.energy_rel_err, r.load);
  } else {
    std::printf("%-20s %-18s %9lld %9.2f %8.4f %8.2f %8.4f %8.3f %8.3f %5.1f\n", s.knob.c_str(),
                s.value.c_str(), static_cast<long long>(r.steps), r.time, r.ms_per_step, r.speedup,
                r.filling, r.coordination, r.coordination_dev, r.load);
  }
  std::fflush(stdout);
}

namespace {

std::string json_escape(const std::string& v) {
  std::string o;
  for (char c : v) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

std::string jnum(double v) {
  return std::isfinite(v) ? num(v, "%.6g") : "null";
}

}  // namespace

void print_json(const Row& r) {
  const Setting& s = r.setting;
  std::string j = "{\"group\": \"" + s.group + "\", \"knob\": \"" + json_escape(s.knob) +
                  "\", \"value\": \"" + json_escape(s.value) +
                  "\", \"ok\": " + (r.ok ? "true" : "false");
  if (!r.ok) j += ", \"error\": \"" + json_escape(r.error) + "\"";
  j += ", \"ms_per_step\": " + jnum(r.ms_per_step) + ", \"speedup\": " + jnum(r.speedup) +
       ", \"time_s\": " + jnum(r.time) + ", \"wall_s\": " + jnum(r.wall) +
       ", \"cpu_s\": " + jnum(r.cpu) + ", \"steps\": " + std::to_string(r.steps);
  if (s.group == "impact") {
    j += ", \"steps_per_collision\": " + jnum(r.steps_per_collision) +
         ", \"gravity_evaluations\": " + std::to_string(r.gravity_evaluations) +
         ", \"pos_rms_err\": " + jnum(r.err.pos_rms_err) +
         ", \"pos_rms_err_max\": " + jnum(r.err.pos_rms_err_max) +
         ", \"vel_rel_err\": " + jnum(r.err.vel_rel_err) +
         ", \"D_max_dev\": " + jnum(r.err.D_max_dev) + ", \"eta_dev\": " + jnum(r.err.eta_dev) +
         ", \"energy_rel_err\": " + jnum(r.err.energy_rel_err) +
         ", \"pareto\": " + (r.pareto ? "true" : "false");
  } else {
    j += ", \"pos_rms_err\": null, \"filling\": " + jnum(r.filling) +
         ", \"coordination\": " + jnum(r.coordination) +
         ", \"filling_dev\": " + jnum(r.filling_dev) +
         ", \"coordination_dev\": " + jnum(r.coordination_dev);
  }
  j += ", \"load\": " + jnum(r.load) + "}";
  std::printf("%s\n", j.c_str());
  std::fflush(stdout);
}

void write_csv(const std::vector<Row>& rows, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw Error(path + ": cannot write");
  f << "group,knob,value,ok,steps_per_collision,steps,gravity_evaluations,time_s,wall_s,cpu_s,ms_"
       "per_step,"
       "speedup,cost_ms_per_ref_step,pos_rms_err,pos_rms_err_max,vel_rel_err,D_max_dev,"
       "eta_dev,energy_rel_err,D_final,eta_final,filling,coordination,filling_dev,"
       "coordination_dev,pareto,load1\n";
  for (const Row& r : rows) {
    const Setting& s = r.setting;
    const bool imp = s.group == "impact";
    auto opt = [&](bool on, double v) { return on ? num(v) : std::string(); };
    f << s.group << ',' << s.knob << ",\"" << s.value << "\"," << (r.ok ? 1 : 0) << ','
      << opt(imp, r.steps_per_collision) << ',' << r.steps << ','
      << (imp ? std::to_string(r.gravity_evaluations) : "") << ',' << num(r.time) << ','
      << num(r.wall) << ',' << num(r.cpu) << ',' << num(r.ms_per_step) << ',' << num(r.speedup)
      << ',' << opt(imp, r.cost) << ',' << opt(imp, r.err.pos_rms_err) << ','
      << opt(imp, r.err.pos_rms_err_max) << ',' << opt(imp, r.err.vel_rel_err) << ','
      << opt(imp, r.err.D_max_dev) << ',' << opt(imp, r.err.eta_dev) << ','
      << opt(imp, r.err.energy_rel_err) << ',' << opt(imp, r.D_final) << ','
      << opt(imp, r.eta_final) << ',' << opt(!imp, r.filling) << ',' << opt(!imp, r.coordination)
      << ',' << opt(!imp, r.filling_dev) << ',' << opt(!imp, r.coordination_dev) << ','
      << (imp ? (r.pareto ? "1" : "0") : "") << ',' << num(r.load, "%.2f") << '\n';
  }
  if (!f) throw Error(path + ": write failed");
}

// Error against cost, log-log, one colour per knob, the Pareto front as a
// dashed line through its points. The reference (error 0) cannot be drawn
// on a log axis; it is the right-most cost and named in the title.
void write_plot(const std::vector<Row>& rows, const std::string& path, const std::string& title) {
  render::PlotSpec spec;
  spec.title = title;
  spec.x = {"time per reference step (ms)", true, {}, {}};
  spec.y = {"RMS position error at tau = 2.92e-3 (mean diameters)", true, {}, {}};
  spec.width = 1200;
  spec.height = 800;
  // Bottom left is cheap and accurate at once: the corner no setting reaches
  // (at the top right the legend hid the dt 1/100 point).
  spec.legend_corner = render::PlotSpec::Corner::BottomLeft;
  std::vector<std::string> knobs;
  for (const Row& r : rows) {
    if (r.setting.group != "impact" || !r.ok || r.setting.knob == "reference") continue;
    if (std::find(knobs.begin(), knobs.end(), r.setting.knob) == knobs.end()) {
      knobs.push_back(r.setting.knob);
    }
  }
  // A floor for exact zeros (e.g. a setting identical to the reference).
  constexpr double kFloor = 1e-16;
  std::vector<std::pair<double, double>> front;
  for (std::size_t k = 0; k < knobs.size(); ++k) {
    render::Series s;
    s.label = knobs[k];
    s.style = render::SeriesStyle::Points;
    s.color = render::series_color(static_cast<int>(k));
    s.width = 9;
    for (const Row& r : rows) {
      if (r.setting.group != "impact" || !r.ok || r.setting.knob != knobs[k]) continue;
      s.x.push_back(r.cost);
      s.y.push_back(std::max(r.err.pos_rms_err, kFloor));
    }
    spec.series.push_back(std::move(s));
  }
  for (const Row& r : rows) {
    if (r.pareto && r.setting.knob != "reference") {
      front.emplace_back(r.cost, std::max(r.err.pos_rms_err, kFloor));
    }
  }
  std::sort(front.begin(), front.end());
  if (!front.empty()) {
    render::Series pf;
    pf.label = "Pareto front";
    pf.style = render::SeriesStyle::Line;
    pf.color = {0, 0, 0, 1};
    pf.dashed = true;
    for (const auto& [c, e] : front) {
      pf.x.push_back(c);
      pf.y.push_back(e);
    }
    spec.series.push_back(std::move(pf));
  }
  render::Renderer renderer(spec.width, spec.height);
  render::write_png(renderer.render(render::build_plot(spec)), path);
}

}  // namespace rubble::bench::accuracy
