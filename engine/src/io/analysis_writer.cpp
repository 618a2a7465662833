// analysis_writer.cpp — the files of an analysis (write_analysis): CSV
// tables, analysis.h5 (group /analysis) and summary.json, whose keys
// (summary_fields) are also what `rubble analyze --json` prints and what a
// sweep may tabulate.
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "io/h5.hpp"
#include "io/text_file.hpp"
#include "rubble/contact.hpp"
#include "rubble/error.hpp"
#include "rubble/record_analysis.hpp"

namespace rubble {

namespace {

namespace fs = std::filesystem;

// One CSV file, written row by row after its header line.
class Csv : public io::TextFile {
 public:
  Csv(const fs::path& path, const char* header) : TextFile(path.string()) {
    std::fprintf(file(), "%s\n", header);
  }
};

// analysis.h5, group /analysis: 1D/2D datasets and scalar float64
// attributes, in HDF5's default format (any h5py reads it).
class H5Out {
 public:
  explicit H5Out(const std::string& path)
      : w_{path}, file_(h5::create_file(path, w_, h5::FileFormat::kDefault)) {}

  hid_t group(const std::string& name) {
    groups_.push_back(h5::create_group(file_, name, w_));
    return groups_.back();
  }
  void doubles(hid_t g, const char* name, const std::vector<double>& v, hsize_t cols = 1) {
    write(g, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, v.data(), v.size(), cols);
  }
  void ints(hid_t g, const char* name, const std::vector<std::int32_t>& v, hsize_t cols = 1) {
    write(g, name, H5T_NATIVE_INT32, H5T_STD_I32LE, v.data(), v.size(), cols);
  }
  void attr(hid_t g, const char* name, double value) { h5::write_attr(g, name, value, w_); }
  void close() {
    groups_.clear();
    h5::check_status(H5Fflush(file_, H5F_SCOPE_LOCAL), w_, "flush");
    file_.reset();
  }

 private:
  // (n / cols) x cols, or n when cols == 1.
  void write(hid_t g, const char* name, hid_t mem, hid_t file_type, const void* data, std::size_t n,
             hsize_t cols) {
    const hsize_t dims[2] = {cols > 0 ? static_cast<hsize_t>(n) / cols : 0, cols};
    h5::write_dataset(g, name, file_type, mem, data,
                      std::span<const hsize_t>(dims, cols > 1 ? 2 : 1), w_);
  }

  h5::Where w_;
  h5::Id file_;
  std::vector<h5::Id> groups_;
};

// The per-frame scalars of the propagation, in the order of propagation.csv
// after D_s1..D_s8 (new columns go at the end, so existing positions stay);
// analysis.h5 /analysis/propagation has one dataset of each, by this name.
struct FrameColumn {
  const char* name;
  bool integer;  // int32 in analysis.h5, %d in the CSV (else float64, %.10g)
  double (*get)(const FrameMetrics&);
};
constexpr FrameColumn kFrameColumns[] = {
    {"moving", true, [](const FrameMetrics& m) { return double(m.moving); }},
    {"u_w", false, [](const FrameMetrics& m) { return m.u_w; }},
    {"eta", false, [](const FrameMetrics& m) { return m.eta; }},
    {"sliding", true, [](const FrameMetrics& m) { return double(m.sliding); }},
    {"rolling", true, [](const FrameMetrics& m) { return double(m.rolling); }},
    {"failures_chain_pair", true,
     [](const FrameMetrics& m) { return double(m.failures_chain_pair); }},
    {"zero_coordination", true, [](const FrameMetrics& m) { return double(m.zero_coordination); }},
    {"scattered", true, [](const FrameMetrics& m) { return double(m.scattered.size()); }},
    {"eta_count", true, [](const FrameMetrics& m) { return double(m.eta_count); }},
    {"moving_chain", true, [](const FrameMetrics& m) { return double(m.moving_chain); }},
    {"moving_chain_chance", false, [](const FrameMetrics& m) { return m.moving_chain_chance; }},
    {"responded", true, [](const FrameMetrics& m) { return double(m.responded_response); }},
    {"responded_chain", true, [](const FrameMetrics& m) { return double(m.responded_chain); }},
    {"responded_chain_chance", false,
     [](const FrameMetrics& m) { return m.responded_chain_chance; }},
    {"reach", false, [](const FrameMetrics& m) { return m.reach; }},
    {"eta_all_n", false, [](const FrameMetrics& m) { return m.eta_all_n; }},
    {"eta_reached_count", true, [](const FrameMetrics& m) { return double(m.eta_reached_count); }},
    {"eta_reached_s1", true, [](const FrameMetrics& m) { return double(m.eta_reached_s1); }},
};

// A number for JSON: NaN and infinities are null.
std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void write_structure_csv(const RecordAnalysis& a, const fs::path& out) {
  const StructureReport& s = a.structure;
  const QuadronTessellation& t = s.tessellation;
  const RecordFrame& first = a.first;
  {
    Csv csv(
        out / "structure.csv",
        "id,x_m,y_m,radius_m,coordination,rattler,boundary,area_m2,sxx,sxy,syx,syy,trace,chain");
    for (std::size_t p = 0; p < a.statics.radius.size(); ++p) {
      std::fprintf(csv.file(),
                   "%zu,%.10g,%.10g,%.10g,%d,%d,%d,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d\n", p,
                   first.x[p], first.y[p], a.statics.radius[p], t.coordination[p], t.rattler[p],
                   t.boundary[p], t.area[p], s.stress[4 * p], s.stress[4 * p + 1],
                   s.stress[4 * p + 2], s.stress[4 * p + 3], s.trace[p], s.chain[p]);
    }
    csv.close();
  }
  {
    Csv csv(out / "trace_histogram.csv", "abs_trace_lo,abs_trace_hi,density");
    for (std::size_t b = 0; b < s.histogram_density.size(); ++b) {
      std::fprintf(csv.file(), "%.10g,%.10g,%.10g\n", s.histogram_edges[b],
                   s.histogram_edges[b + 1], s.histogram_density[b]);
    }
    csv.close();
  }
  Csv csv(out / "quadrons.csv",
          "particle,cell,ax_m,ay_m,bx_m,by_m,area_m2,outer,overlapping,convex");
  for (const Quadron& q : t.quadrons) {
    std::fprintf(csv.file(), "%d,%d,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%d,%d\n", q.particle, q.cell,
                 q.ax, q.ay, q.bx, q.by, q.area, q.outer ? 1 : 0, q.overlapping ? 1 : 0,
                 q.convex ? 1 : 0);
  }
  csv.close();
}

void write_structure_h5(const RecordAnalysis& a, H5Out& h5) {
  const StructureReport& s = a.structure;
  const QuadronTessellation& t = s.tessellation;
  const hid_t gs = h5.group("/analysis/structure");
  std::vector<std::int32_t> chain(s.chain.begin(), s.chain.end());
  std::vector<std::int32_t> rattler(t.rattler.begin(), t.rattler.end());
  h5.doubles(gs, "area", t.area);
  h5.doubles(gs, "stress", s.stress, 4);
  h5.doubles(gs, "trace", s.trace);
  h5.ints(gs, "chain", chain);
  h5.ints(gs, "rattler", rattler);
  h5.ints(gs, "coordination", t.coordination);
  h5.doubles(gs, "histogram_edges", s.histogram_edges);
  h5.doubles(gs, "histogram_density", s.histogram_density);
  h5.attr(gs, "filling_fraction", s.filling_fraction);
  h5.attr(gs, "filling_fraction_hull", s.filling_fraction_hull);
  h5.attr(gs, "coordination_all", s.coordination_all);
  h5.attr(gs, "coordination_no_rattlers", s.coordination_no_rattlers);
  h5.attr(gs, "coordination_bulk", s.coordination_bulk);
  h5.attr(gs, "tessellation_rel_error", t.tessellation_rel_error());
  h5.attr(gs, "overlapping_quadron_fraction", t.overlap_fraction());
  h5.attr(gs, "particle_area_excess", t.particle_area_excess());
  h5.attr(gs, "nonpositive_area_count", t.nonpositive_area);
  h5.attr(gs, "nonpositive_signed_area_count", t.nonpositive_signed_area);
  h5.attr(gs, "median_over_max_trace", s.median_over_max);
  h5.attr(gs, "p_trace_above_threshold", s.p_trace_above);
  h5.attr(gs, "trace_threshold", a.options.trace_threshold);
  h5.attr(gs, "radius_of_gyration_m", s.radius_of_gyration);
  h5.attr(gs, "tail_scale", s.tail.scale);
  h5.attr(gs, "tail_ks", s.tail.ks);
  h5.attr(gs, "sigma0", a.units.sigma0);
}

void write_propagation_csv(const RecordAnalysis& a, const fs::path& out) {
  std::string header = "frame,step,tau,D,D_s1,D_s2,D_s3,D_s4,D_s5,D_s6,D_s7,D_s8";
  for (const FrameColumn& c : kFrameColumns) header += std::string(",") + c.name;
  Csv prop(out / "propagation.csv", header.c_str());
  Csv fail(out / "failures.csv", "frame,step,tau,i,j,x_m,y_m,sliding,rolling,chain_pair");
  Csv scat(out / "scattered.csv", "frame,step,tau,particle,x_m,y_m");
  Csv speed(out / "chain_speeds.csv",
            "frame,step,tau,bin,d_lo_l0,d_hi_l0,count,mean_u_rel,max_u_rel");
  const double bin_width = a.options.bin_width;
  for (std::size_t k = 0; k < a.frames.size(); ++k) {
    const FrameMetrics& m = a.frames[k];
    const int frame = static_cast<int>(k);
    const auto step = static_cast<long long>(m.step);
    std::fprintf(prop.file(), "%d,%lld,%.10g,%.10g", frame, step, m.tau, m.D);
    for (double d : m.D_sector) std::fprintf(prop.file(), ",%.10g", d);
    for (const FrameColumn& c : kFrameColumns) {
      if (c.integer) {
        std::fprintf(prop.file(), ",%lld", static_cast<long long>(c.get(m)));
      } else {
        std::fprintf(prop.file(), ",%.10g", c.get(m));
      }
    }
    std::fputc('\n', prop.file());
    for (const FailureEvent& e : m.failures) {
      std::fprintf(fail.file(), "%d,%lld,%.10g,%d,%d,%.10g,%.10g,%d,%d,%d\n", frame, step, m.tau,
                   e.i, e.j, e.x, e.y, (e.flags & kSliding) ? 1 : 0, (e.flags & kRolling) ? 1 : 0,
                   e.chain_pair ? 1 : 0);
    }
    const std::vector<double>& at = a.scattered_positions[k];
    for (std::size_t q = 0; q < m.scattered.size(); ++q) {
      std::fprintf(scat.file(), "%d,%lld,%.10g,%d,%.10g,%.10g\n", frame, step, m.tau,
                   m.scattered[q], at[2 * q], at[2 * q + 1]);
    }
    for (std::size_t b = 0; b < m.chain_speed_count.size(); ++b) {
      std::fprintf(speed.file(), "%d,%lld,%.10g,%zu,%.10g,%.10g,%d,%.10g,%.10g\n", frame, step,
                   m.tau, b, static_cast<double>(b) * bin_width,
                   static_cast<double>(b + 1) * bin_width, m.chain_speed_count[b],
                   m.chain_speed_mean[b], m.chain_speed_max[b]);
    }
  }
  prop.close();
  fail.close();
  scat.close();
  speed.close();
}

void write_propagation_h5(const RecordAnalysis& a, H5Out& h5) {
  std::vector<double> tau, D, Dsec;
  std::vector<std::int32_t> step;
  for (const FrameMetrics& m : a.frames) {
    step.push_back(static_cast<std::int32_t>(m.step));
    tau.push_back(m.tau);
    D.push_back(m.D);
    Dsec.insert(Dsec.end(), m.D_sector.begin(), m.D_sector.end());
  }
  const hid_t gp = h5.group("/analysis/propagation");
  h5.ints(gp, "step", step);
  h5.doubles(gp, "tau", tau);
  h5.doubles(gp, "D", D);
  h5.doubles(gp, "D_sector", Dsec, 8);
  std::vector<double> values(a.frames.size());
  std::vector<std::int32_t> counts(a.frames.size());
  for (const FrameColumn& c : kFrameColumns) {
    for (std::size_t k = 0; k < a.frames.size(); ++k) {
      values[k] = c.get(a.frames[k]);
      counts[k] = static_cast<std::int32_t>(values[k]);
    }
    if (c.integer) {
      h5.ints(gp, c.name, counts);
    } else {
      h5.doubles(gp, c.name, values);
    }
  }
  h5.doubles(gp, "response_tau", a.response_tau);
  h5.attr(gp, "impact_particle", a.impact.particle);
  h5.attr(gp, "u_impact", a.impact.u_impact);
  h5.attr(gp, "u_threshold", a.summary.u_threshold);
  h5.attr(gp, "radius_of_gyration_m", a.radius_of_gyration);
}

}  // namespace

std::vector<SummaryField> summary_fields(const AnalysisSummary& s) {
  std::vector<SummaryField> f = {
      {"record", 0, &s.record},
      {"particles", static_cast<double>(s.particles)},
      {"frames", static_cast<double>(s.frames)},
      {"filling_fraction", s.filling_fraction},
      {"filling_fraction_hull", s.filling_fraction_hull},
      {"coordination_all", s.coordination_all},
      {"coordination_no_rattlers", s.coordination_no_rattlers},
      {"coordination_bulk", s.coordination_bulk},
      {"bulk_particles", static_cast<double>(s.bulk_particles)},
      {"rattlers", static_cast<double>(s.rattlers)},
      {"tessellation_rel_error", s.tessellation_rel_error},
      {"overlapping_quadron_fraction", s.overlapping_quadron_fraction},
      {"particle_area_excess", s.particle_area_excess},
      {"nonpositive_area_count", static_cast<double>(s.nonpositive_area_count)},
      {"nonpositive_signed_area_count", static_cast<double>(s.nonpositive_signed_area_count)},
      {"median_abs_trace", s.median_abs_trace},
      {"max_abs_trace", s.max_abs_trace},
      {"median_over_max_trace", s.median_over_max_trace},
      {"p_trace_gt_100", s.p_trace_gt_100},
      {"trace_threshold", s.trace_threshold},
      {"tail_scale", s.tail_scale},
      {"tail_ks", s.tail_ks},
      {"radius_of_gyration_m", s.radius_of_gyration_m},
      {"radius_of_gyration_l0", s.radius_of_gyration_l0},
      {"sigma0", s.sigma0},
      {"t0", s.t0},
      {"v0", s.v0},
      {"l0", s.l0},
      {"components", static_cast<double>(s.components)},
      {"void_cells", static_cast<double>(s.void_cells)},
  };
  if (!s.has_propagation) return f;
  const std::vector<SummaryField> dynamic = {
      {"impact_particle", static_cast<double>(s.impact_particle)},
      {"u_impact", s.u_impact},
      {"impact_source", 0, &s.impact_source},
      {"u_threshold", s.u_threshold},
      {"tau_final", s.tau_final},
      {"D_final", s.D_final},
      {"eta_min", s.eta_min},
      {"eta_max", s.eta_max},
      {"scattered_final", static_cast<double>(s.scattered_final)},
      {"response_delay", s.response_delay},
      {"response_delay_bins", static_cast<double>(s.response_delay_bins)},
      {"response_delay_chain_first", static_cast<double>(s.response_delay_chain_first)},
  };
  f.insert(f.end(), dynamic.begin(), dynamic.end());
  return f;
}

const std::vector<std::string>& summary_number_keys() {
  static const std::vector<std::string> keys = [] {
    AnalysisSummary s;
    s.has_propagation = true;
    std::vector<std::string> k;
    for (const SummaryField& f : summary_fields(s)) {
      if (!f.text) k.emplace_back(f.key);
    }
    return k;
  }();
  return keys;
}

std::string analysis_json(const AnalysisSummary& summary) {
  std::string json = "{";
  for (const SummaryField& f : summary_fields(summary)) {
    if (json.size() > 1) json += ", ";
    json += json_string(f.key) + ": " + (f.text ? json_string(*f.text) : json_number(f.number));
  }
  return json + "}";
}

void write_analysis(const RecordAnalysis& a, const std::string& dir) {
  const fs::path out(dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw Error(out.string() + ": cannot create folder: " + ec.message());
  write_structure_csv(a, out);
  H5Out h5((out / "analysis.h5").string());
  h5.group("/analysis");
  write_structure_h5(a, h5);
  if (a.summary.has_propagation) {
    write_propagation_csv(a, out);
    write_propagation_h5(a, h5);
  }
  h5.close();

  const std::string path = (out / "summary.json").string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw Error(path + ": cannot open for writing");
  std::fprintf(f, "%s\n", analysis_json(a.summary).c_str());
  if (std::fclose(f) != 0) throw Error(path + ": write failed");
}

}  // namespace rubble
