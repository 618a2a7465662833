// sweep_summary.cpp — what a sweep gathers: one row per case (axes, status,
// metrics, error) as CSV and as an HDF5 table (rubble/table.hpp), the
// ensemble statistics per axis point (mean, sd, 95% Student-t interval over
// the ensemble axes, e.g. the realizations' seeds), a plot of each metric
// against each numeric axis, and the wall times apart (timings.csv: the only
// file that differs between two runs of the same sweep).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "rubble/error.hpp"
#include "rubble/render/image.hpp"
#include "rubble/render/plot.hpp"
#include "rubble/render/renderer.hpp"
#include "rubble/table.hpp"
#include "sweep.hpp"

namespace rubble::cli::sweep {

namespace fs = std::filesystem;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string num(double v) {
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// A CSV field: quoted when it holds a comma, quote or line break.
std::string csv(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' || c == '\r' ? ' ' : c;
  }
  return out + "\"";
}

// An axis value for people: strings without their TOML quotes.
std::string shown(const std::string& canonical) {
  if (canonical.size() >= 2 && canonical.front() == '"')
    return canonical.substr(1, canonical.size() - 2);
  return canonical;
}

void write_file(const fs::path& p, const std::string& text) {
  const std::string tmp = p.string() + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) throw Error(tmp + ": cannot write");
  }
  fs::rename(tmp, p);
}

// Cases grouped by their values on the axes that are not ensemble axes
// (each group's cases differ only in, e.g., the seed).
std::vector<int> point_axes(const Sweep& sw) {
  std::vector<int> g;
  for (std::size_t a = 0; a < sw.axes.size(); ++a) {
    if (!sw.axes[a].ensemble) g.push_back(static_cast<int>(a));
  }
  return g;
}

std::vector<int> key_of(const SweepCase& c, const std::vector<int>& axes) {
  std::vector<int> k;
  for (int a : axes) k.push_back(c.at[static_cast<std::size_t>(a)]);
  return k;
}

double metric_of(const TaskResult& r, const std::string& m) {
  if (!r.ok) return kNaN;
  const auto it = r.metrics.find(m);
  return it == r.metrics.end() ? kNaN : it->second;
}

void draw_plots(const Sweep& sw, const std::string& dir,
                const std::vector<const TaskResult*>& res) {
  const fs::path pdir = fs::path(dir) / "plots";
  fs::create_directories(pdir);
  render::Renderer renderer(960, 640);
  const std::vector<int> points = point_axes(sw);
  for (std::size_t a = 0; a < sw.axes.size(); ++a) {
    const SweepAxis& ax = sw.axes[a];
    if (!ax.numeric) continue;
    // One series per combination of the other point axes.
    std::vector<int> others;
    for (int g : points) {
      if (g != static_cast<int>(a)) others.push_back(g);
    }
    std::map<std::vector<int>, std::vector<int>> series;  // key -> case indices
    for (const SweepCase& c : sw.cases) series[key_of(c, others)].push_back(c.index);
    const double lo = *std::min_element(ax.numbers.begin(), ax.numbers.end());
    const double hi = *std::max_element(ax.numbers.begin(), ax.numbers.end());
    const bool log_x = lo > 0 && hi >= 100 * lo;
    for (const std::string& m : sw.metrics) {
      render::PlotSpec p;
      p.title =
          m + " vs " + ax.key + (points.size() < sw.axes.size() ? " (mean, 95% interval)" : "");
      p.x.label = ax.key;
      p.x.log = log_x;
      p.y.label = m;
      int k = 0;
      bool any = false;
      for (const auto& [key, cases] : series) {
        if (k >= 10) break;
        std::string label;
        for (std::size_t i = 0; i < others.size(); ++i) {
          const SweepAxis& o = sw.axes[static_cast<std::size_t>(others[i])];
          label += (label.empty() ? "" : ", ") + o.key + " = " +
                   shown(o.values[static_cast<std::size_t>(key[i])]);
        }
        render::Series mean, bars, raw;
        mean.label = label;
        mean.color = bars.color = raw.color = render::series_color(k);
        raw.color.a = 0.45f;
        raw.style = render::SeriesStyle::Points;
        bars.width = 1.5f;
        for (std::size_t v = 0; v < ax.values.size(); ++v) {
          std::vector<double> vals;
          for (int c : cases) {
            if (sw.cases[static_cast<std::size_t>(c)].at[a] != static_cast<int>(v)) continue;
            const double y = metric_of(*res[static_cast<std::size_t>(c)], m);
            vals.push_back(y);
            if (std::isfinite(y)) {
              raw.x.push_back(ax.numbers[v]);
              raw.y.push_back(y);
            }
          }
          const EnsembleStats s = ensemble_stats(vals);
          if (s.n == 0) continue;
          any = true;
          mean.x.push_back(ax.numbers[v]);
          mean.y.push_back(s.mean);
          if (std::isfinite(s.ci_lo)) {
            bars.x.insert(bars.x.end(), {ax.numbers[v], ax.numbers[v], kNaN});
            bars.y.insert(bars.y.end(), {s.ci_lo, s.ci_hi, kNaN});
          }
        }
        // Sort the mean line by x (axis values may be listed in any order).
        std::vector<std::size_t> order(mean.x.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::sort(order.begin(), order.end(),
                  [&](std::size_t i, std::size_t j) { return mean.x[i] < mean.x[j]; });
        render::Series sorted = mean;
        for (std::size_t i = 0; i < order.size(); ++i) {
          sorted.x[i] = mean.x[order[i]];
          sorted.y[i] = mean.y[order[i]];
        }
        render::Series dots = sorted;
        dots.label.clear();
        dots.style = render::SeriesStyle::Points;
        p.series.push_back(sorted);
        p.series.push_back(dots);
        if (!bars.x.empty()) p.series.push_back(bars);
        if (!raw.x.empty()) p.series.push_back(raw);
        ++k;
      }
      p.legend = others.size() > 0;
      if (!any) continue;
      std::string stem = m + "_vs_" + ax.key;
      std::replace(stem.begin(), stem.end(), '.', '_');
      try {
        render::write_png(renderer.render(render::build_plot(p)),
                          (pdir / (stem + ".png")).string());
      } catch (const Error& e) {
        std::fprintf(stderr, "sweep: plot %s: %s\n", stem.c_str(), e.what());
      }
    }
  }
}

}  // namespace

int write_summary(const Sweep& sw, const std::string& dir, const std::vector<TaskResult>& results,
                  bool plots) {
  const std::size_t nf = sw.formations.size();
  std::vector<const TaskResult*> res;
  for (std::size_t c = 0; c < sw.cases.size(); ++c) res.push_back(&results[nf + c]);
  int failed = 0;

  // summary.csv and the /cases table: one row per case.
  std::ostringstream s;
  s << "case,id,status";
  for (const SweepAxis& a : sw.axes) s << "," << csv(a.key);
  for (const std::string& m : sw.metrics) s << "," << m;
  s << ",error\n";
  std::vector<TableColumn> cols;
  cols.push_back({"case", false, {}, {}});
  cols.push_back({"id", true, {}, {}});
  cols.push_back({"status", true, {}, {}});
  for (const SweepAxis& a : sw.axes) cols.push_back({a.key, !a.numeric, {}, {}});
  for (const std::string& m : sw.metrics) cols.push_back({m, false, {}, {}});
  cols.push_back({"error", true, {}, {}});
  for (const SweepCase& c : sw.cases) {
    const TaskResult& r = *res[static_cast<std::size_t>(c.index)];
    failed += !r.ok;
    s << c.index << "," << c.id << "," << (r.ok ? "ok" : "failed");
    std::size_t k = 0;
    cols[k++].numbers.push_back(c.index);
    cols[k++].strings.push_back(c.id);
    cols[k++].strings.push_back(r.ok ? "ok" : "failed");
    for (std::size_t a = 0; a < sw.axes.size(); ++a) {
      const SweepAxis& ax = sw.axes[a];
      const std::size_t v = static_cast<std::size_t>(c.at[a]);
      s << "," << csv(shown(ax.values[v]));
      if (ax.numeric) {
        cols[k++].numbers.push_back(ax.numbers[v]);
      } else {
        cols[k++].strings.push_back(shown(ax.values[v]));
      }
    }
    for (const std::string& m : sw.metrics) {
      const double v = metric_of(r, m);
      s << "," << num(v);
      cols[k++].numbers.push_back(v);
    }
    s << "," << csv(r.ok ? "" : r.error) << "\n";
    cols[k++].strings.push_back(r.ok ? "" : r.error);
  }
  write_file(fs::path(dir) / "summary.csv", s.str());

  // stats.csv and /stats: per point of the non-ensemble axes and metric.
  const std::vector<int> points = point_axes(sw);
  std::map<std::vector<int>, std::vector<int>> groups;
  for (const SweepCase& c : sw.cases) groups[key_of(c, points)].push_back(c.index);
  std::ostringstream st;
  for (int a : points) st << csv(sw.axes[static_cast<std::size_t>(a)].key) << ",";
  st << "metric,n,mean,sd,ci95_lo,ci95_hi\n";
  std::vector<TableColumn> scols;
  for (int a : points) {
    const SweepAxis& ax = sw.axes[static_cast<std::size_t>(a)];
    scols.push_back({ax.key, !ax.numeric, {}, {}});
  }
  for (const char* n : {"metric"}) scols.push_back({n, true, {}, {}});
  for (const char* n : {"n", "mean", "sd", "ci95_lo", "ci95_hi"})
    scols.push_back({n, false, {}, {}});
  std::size_t srows = 0;
  for (const auto& [key, cases] : groups) {
    for (const std::string& m : sw.metrics) {
      std::vector<double> vals;
      for (int c : cases) vals.push_back(metric_of(*res[static_cast<std::size_t>(c)], m));
      const EnsembleStats e = ensemble_stats(vals);
      std::size_t k = 0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const SweepAxis& ax = sw.axes[static_cast<std::size_t>(points[i])];
        const std::size_t v = static_cast<std::size_t>(key[i]);
        st << csv(shown(ax.values[v])) << ",";
        if (ax.numeric) {
          scols[k++].numbers.push_back(ax.numbers[v]);
        } else {
          scols[k++].strings.push_back(shown(ax.values[v]));
        }
      }
      st << m << "," << e.n << "," << num(e.mean) << "," << num(e.sd) << "," << num(e.ci_lo) << ","
         << num(e.ci_hi) << "\n";
      scols[k++].strings.push_back(m);
      for (double v : {static_cast<double>(e.n), e.mean, e.sd, e.ci_lo, e.ci_hi})
        scols[k++].numbers.push_back(v);
      ++srows;
    }
  }
  write_file(fs::path(dir) / "stats.csv", st.str());

  write_tables((fs::path(dir) / "summary.h5").string(),
               {{"cases", std::move(cols), sw.cases.size()}, {"stats", std::move(scols), srows}});

  // Wall times apart: they differ between runs of the same sweep.
  std::ostringstream t;
  t << "task,kind,status,wall_seconds,run_seconds,analysis_seconds,worker\n";
  for (int k = 0; k < task_count(sw); ++k) {
    const TaskResult& r = results[static_cast<std::size_t>(k)];
    t << csv(task_name(sw, k)) << "," << (is_formation(sw, k) ? "formation" : "case") << ","
      << (r.ok ? "ok" : "failed") << "," << num(r.wall_seconds) << "," << num(r.run_seconds) << ","
      << num(r.analysis_seconds) << "," << csv(r.worker) << "\n";
  }
  write_file(fs::path(dir) / "timings.csv", t.str());

  if (plots) {
    try {
      draw_plots(sw, dir, res);
    } catch (const Error& e) {
      std::fprintf(stderr, "sweep: no plots: %s\n", e.what());
    }
  }
  return failed;
}

}  // namespace rubble::cli::sweep
