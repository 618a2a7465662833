// cmd_analyze.cpp — `rubble analyze RECORD.h5 [-o DIR] [--json]`: quadron
// areas, particle stress and force chains of the record's first frame (the
// pre-impact structure) and, for records with more frames, the propagation
// measures of the impact (D, D per sector, u_w, eta, failures, scattered
// particles, chain speeds). Writes CSV files, summary.json and analysis.h5
// (group /analysis) into DIR.
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "analyze.hpp"
#include "commands.hpp"
#include "record_render.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/units.hpp"
#include "validate.hpp"

namespace rubble::cli {

namespace {

using Options = AnalyzeOptions;

// The impact of a record: from the record's extra attributes, the command
// line, or (last resort) guessed from the velocities.
struct Impact {
  int particle = -1;
  double dir_x = 0, dir_y = 0;
  double u_impact = 0;
  double time = 0;  // run time of the impulse (s)
  std::string source;
};

// One CSV file, written row by row.
class Csv {
 public:
  Csv(const std::filesystem::path& path, const char* header) : path_(path.string()) {
    f_ = std::fopen(path_.c_str(), "w");
    if (!f_) throw Error(path_ + ": cannot open for writing");
    std::fprintf(f_, "%s\n", header);
  }
  ~Csv() {
    if (f_) std::fclose(f_);
  }
  Csv(const Csv&) = delete;
  Csv& operator=(const Csv&) = delete;
  std::FILE* file() { return f_; }
  void close() {
    const bool bad = std::ferror(f_) != 0;
    const bool failed = std::fclose(f_) != 0;
    f_ = nullptr;
    if (bad || failed) throw Error(path_ + ": write failed");
  }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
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

// Parses a double from the record's extra attributes; false if absent.
bool extra_double(const RecordMeta& meta, const std::string& key, double& out) {
  const auto it = meta.extra.find(key);
  if (it == meta.extra.end()) return false;
  try {
    std::size_t used = 0;
    out = std::stod(it->second, &used);
    return used > 0;
  } catch (const std::exception&) {
    throw Error("record attribute extra." + key + " = '" + it->second + "': not a number");
  }
}

// Finds the impact: command line first, then the record's attributes
// extra.impact.{target, direction_x, direction_y, u_impact | speed, time},
// then a guess: the fastest particle of the first frame in which one
// particle moves much faster (100x) than the median.
Impact find_impact(const Options& opt, const RecordReader& rec, const Units& units,
                   const RecordFrame& first) {
  Impact im;
  im.time = first.time;
  const RecordMeta& meta = rec.meta();
  double v = 0;
  if (extra_double(meta, "impact.target", v)) {
    im.particle = static_cast<int>(v);
    im.source = "record";
  }
  if (extra_double(meta, "impact.direction_x", v)) im.dir_x = v;
  if (extra_double(meta, "impact.direction_y", v)) im.dir_y = v;
  if (extra_double(meta, "impact.u_impact", v)) im.u_impact = v;
  if (im.u_impact <= 0 && extra_double(meta, "impact.speed", v)) im.u_impact = v / units.v0;
  if (extra_double(meta, "impact.time", v)) im.time = v;

  if (opt.impact_particle >= 0) {
    im.particle = opt.impact_particle;
    im.source = "command line";
  }
  if (opt.impact_direction.size() == 2) {
    im.dir_x = opt.impact_direction[0];
    im.dir_y = opt.impact_direction[1];
  }
  if (opt.u_impact > 0) im.u_impact = opt.u_impact;

  // Guess what is still missing from the velocities.
  const bool need_particle = im.particle < 0;
  const bool need_dir = im.dir_x == 0 && im.dir_y == 0;
  const bool need_speed = !(im.u_impact > 0);
  if (need_particle || need_dir || need_speed) {
    const int frames = std::min(rec.frame_count(), 3);
    for (int k = 0; k < frames; ++k) {
      const RecordFrame fr = k == 0 ? first : rec.frame(k);
      std::vector<double> speed(fr.vx.size());
      for (std::size_t p = 0; p < speed.size(); ++p) speed[p] = std::hypot(fr.vx[p], fr.vy[p]);
      if (speed.empty()) break;
      const int fastest =
          need_particle
              ? static_cast<int>(std::max_element(speed.begin(), speed.end()) - speed.begin())
              : im.particle;
      if (fastest < 0 || static_cast<std::size_t>(fastest) >= speed.size()) break;
      std::vector<double> sorted = speed;
      std::nth_element(sorted.begin(),
                       sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                       sorted.end());
      const double median = sorted[sorted.size() / 2];
      if (!(speed[fastest] > 0) || speed[fastest] < 100 * median) continue;
      if (need_particle) im.particle = fastest;
      if (need_dir) {
        im.dir_x = fr.vx[fastest];
        im.dir_y = fr.vy[fastest];
      }
      if (need_speed) im.u_impact = speed[fastest] / units.v0;
      im.source = im.source.empty() ? "guessed from the velocities of frame " + std::to_string(k)
                                    : im.source + " + guessed (frame " + std::to_string(k) + ")";
      break;
    }
  }
  return im;
}

// ------------------------------------------------------------------ HDF5

// Minimal writer of the /analysis group: 1D/2D datasets and scalar attributes.
class H5Out {
 public:
  explicit H5Out(const std::string& path) : path_(path) {
    file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file_ < 0) throw Error(path + ": cannot create HDF5 file");
  }
  ~H5Out() {
    for (auto it = groups_.rbegin(); it != groups_.rend(); ++it) H5Gclose(*it);
    if (file_ >= 0) H5Fclose(file_);
  }
  H5Out(const H5Out&) = delete;
  H5Out& operator=(const H5Out&) = delete;

  hid_t group(const std::string& name) {
    const hid_t g = H5Gcreate2(file_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g < 0) throw Error(path_ + ": cannot create group " + name);
    groups_.push_back(g);
    return g;
  }
  void doubles(hid_t g, const char* name, const std::vector<double>& v, hsize_t cols = 1) {
    write(g, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, v.data(), v.size(), cols);
  }
  void ints(hid_t g, const char* name, const std::vector<std::int32_t>& v, hsize_t cols = 1) {
    write(g, name, H5T_NATIVE_INT32, H5T_STD_I32LE, v.data(), v.size(), cols);
  }
  void attr(hid_t g, const char* name, double value) {
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(g, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t st = a < 0 ? -1 : H5Awrite(a, H5T_NATIVE_DOUBLE, &value);
    if (a >= 0) H5Aclose(a);
    H5Sclose(space);
    if (st < 0) throw Error(path_ + ": cannot write attribute " + name);
  }
  void close() {
    for (auto it = groups_.rbegin(); it != groups_.rend(); ++it) H5Gclose(*it);
    groups_.clear();
    const herr_t st = H5Fclose(file_);
    file_ = -1;
    if (st < 0) throw Error(path_ + ": cannot close HDF5 file");
  }

 private:
  void write(hid_t g, const char* name, hid_t mem, hid_t file_type, const void* data, std::size_t n,
             hsize_t cols) {
    const hsize_t dims[2] = {cols > 0 ? static_cast<hsize_t>(n) / cols : 0, cols};
    const hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
    const hid_t d = H5Dcreate2(g, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const herr_t st =
        d < 0 ? -1 : (n > 0 ? H5Dwrite(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0);
    if (d >= 0) H5Dclose(d);
    H5Sclose(space);
    if (st < 0) throw Error(path_ + ": cannot write dataset " + name);
  }

  std::string path_;
  hid_t file_ = -1;
  std::vector<hid_t> groups_;
};

// ------------------------------------------------------------ the command

std::string run_analyze(const Options& opt) {
  const RecordReader rec(opt.record);
  const RecordStatic& st = rec.statics();
  const int frames = rec.frame_count();
  if (frames < 1) throw Error(opt.record + ": the record holds no frame");
  if (!rec.fields().contacts) {
    throw Error(opt.record +
                ": the record has no contacts; write it with [output] contacts = true");
  }
  const std::size_t n = st.radius.size();
  const RecordFrame first = rec.frame(0);

  // Units: the record's (pre-impact), recomputed from the first frame if the
  // record left them at their defaults.
  Units units = rec.meta().units;
  const bool default_units =
      units.l0 == 1 && units.t0 == 1 && units.sigma0 == 1 && units.g_bar == 1;
  if (default_units || !(units.sigma0 > 0) || !(units.t0 > 0)) {
    units = compute_units(first.x, first.y, st.radius, st.mass,
                          rec.meta().world.gravitational_constant);
  }

  // Output folder: -o DIR, default <record stem>_analysis beside the record.
  std::filesystem::path out = opt.out;
  if (out.empty()) {
    std::filesystem::path p(opt.record);
    std::string stem = p.filename().string();
    for (const char* ext : {".partial", ".h5"}) {
      const std::string e(ext);
      if (stem.size() > e.size() && stem.compare(stem.size() - e.size(), e.size(), e) == 0) {
        stem.resize(stem.size() - e.size());
      }
    }
    out = p.parent_path() / (stem + "_analysis");
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw Error(out.string() + ": cannot create folder: " + ec.message());

  // Pre-impact structure.
  StructureOptions so;
  so.chain_fraction = opt.chain_fraction;
  so.trace_threshold = opt.trace_threshold;
  so.histogram_bins = opt.histogram_bins;
  const StructureReport s =
      analyze_structure(StructureInput{first.x, first.y, st.radius, st.mass, st.inertia,
                                       first.omega, first.torque, first.contacts, units},
                        so);
  const QuadronTessellation& t = s.tessellation;
  {
    Csv csv(
        out / "structure.csv",
        "id,x_m,y_m,radius_m,coordination,rattler,boundary,area_m2,sxx,sxy,syx,syy,trace,chain");
    for (std::size_t p = 0; p < n; ++p) {
      std::fprintf(csv.file(),
                   "%zu,%.10g,%.10g,%.10g,%d,%d,%d,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d\n", p,
                   first.x[p], first.y[p], st.radius[p], t.coordination[p], t.rattler[p],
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
  {
    Csv csv(out / "quadrons.csv",
            "particle,cell,ax_m,ay_m,bx_m,by_m,area_m2,outer,overlapping,convex");
    for (const Quadron& q : t.quadrons) {
      std::fprintf(csv.file(), "%d,%d,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%d,%d\n", q.particle, q.cell,
                   q.ax, q.ay, q.bx, q.by, q.area, q.outer ? 1 : 0, q.overlapping ? 1 : 0,
                   q.convex ? 1 : 0);
    }
    csv.close();
  }

  H5Out h5((out / "analysis.h5").string());
  h5.group("/analysis");
  const hid_t gs = h5.group("/analysis/structure");
  {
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
    h5.attr(gs, "coordination_all", s.coordination_all);
    h5.attr(gs, "coordination_no_rattlers", s.coordination_no_rattlers);
    h5.attr(gs, "tessellation_rel_error", t.tessellation_rel_error());
    h5.attr(gs, "overlapping_quadron_fraction", t.overlap_fraction());
    h5.attr(gs, "particle_area_excess", t.particle_area_excess());
    h5.attr(gs, "nonpositive_area_count", t.nonpositive_area);
    h5.attr(gs, "nonpositive_signed_area_count", t.nonpositive_signed_area);
    h5.attr(gs, "median_over_max_trace", s.median_over_max);
    h5.attr(gs, "p_trace_above_threshold", s.p_trace_above);
    h5.attr(gs, "trace_threshold", opt.trace_threshold);
    h5.attr(gs, "radius_of_gyration_m", s.radius_of_gyration);
    h5.attr(gs, "tail_scale", s.tail.scale);
    h5.attr(gs, "tail_ks", s.tail.ks);
    h5.attr(gs, "sigma0", units.sigma0);
  }

  // Propagation over all frames (the first one is tau ~ 0).
  std::string json_dynamic;
  std::string summary_dynamic;
  Impact im;
  if (frames > 1) {
    im = find_impact(opt, rec, units, first);
    if (im.particle < 0 || !(im.u_impact > 0) || (im.dir_x == 0 && im.dir_y == 0)) {
      throw Error(opt.record +
                  ": cannot tell the impact; give --impact-particle, --impact-direction and "
                  "--u-impact");
    }
    PropagationSetup ps;
    ps.x = first.x;
    ps.y = first.y;
    ps.mass = st.mass;
    ps.radius = st.radius;
    ps.pre_trace = s.trace;
    ps.pre_coordination = t.coordination;
    ps.pre_contacts = first.contacts;
    ps.units = units;
    ps.dt = rec.meta().world.dt;
    ps.impact_time = im.time;
    ps.impact_particle = im.particle;
    ps.impact_dir_x = im.dir_x;
    ps.impact_dir_y = im.dir_y;
    ps.u_impact = im.u_impact;
    PropagationOptions po;
    po.alpha = opt.alpha;
    po.u_threshold = opt.u_threshold;
    po.window_t0 = opt.window_t0;
    po.s1_fraction = opt.s1;
    po.s2_fraction = opt.s2;
    po.bin_width = opt.bin_width;
    PropagationAnalyzer an(ps, po);

    Csv prop(out / "propagation.csv",
             "frame,step,tau,D,D_s1,D_s2,D_s3,D_s4,D_s5,D_s6,D_s7,D_s8,moving,u_w,eta,sliding,"
             "rolling,failures_chain_pair,zero_coordination,scattered,eta_count");
    Csv fail(out / "failures.csv", "frame,step,tau,i,j,x_m,y_m,sliding,rolling,chain_pair");
    Csv scat(out / "scattered.csv", "frame,step,tau,particle,x_m,y_m");
    Csv speed(out / "chain_speeds.csv",
              "frame,step,tau,bin,d_lo_l0,d_hi_l0,count,mean_u_rel,max_u_rel");
    QuadronTessellation tq;
    std::vector<double> stress(4 * n);
    const double scale = nondimensional_stress_scale(units);
    std::vector<double> tau, D, Dsec, uw, eta;
    std::vector<std::int32_t> step, sliding, rolling, scattered;
    for (int k = 0; k < frames; ++k) {
      const RecordFrame fr = k == 0 ? first : rec.frame(k);
      // Dynamic stress: the stored tensors, or from the frame's contacts.
      record_frame_stress(rec, fr, scale, tq, stress);
      PropagationFrame pf;
      pf.step = fr.step;
      pf.time = fr.time;
      pf.x = fr.x;
      pf.y = fr.y;
      pf.vx = fr.vx;
      pf.vy = fr.vy;
      pf.contacts = fr.contacts;
      pf.has_contacts = true;
      pf.stress = stress;
      const FrameMetrics& m = an.add_frame(pf);
      std::fprintf(prop.file(), "%d,%lld,%.10g,%.10g", k, static_cast<long long>(m.step), m.tau,
                   m.D);
      for (double d : m.D_sector) std::fprintf(prop.file(), ",%.10g", d);
      std::fprintf(prop.file(), ",%d,%.10g,%.10g,%d,%d,%d,%d,%zu,%d\n", m.moving, m.u_w, m.eta,
                   m.sliding, m.rolling, m.failures_chain_pair, m.zero_coordination,
                   m.scattered.size(), m.eta_count);
      for (const FailureEvent& e : m.failures) {
        std::fprintf(fail.file(), "%d,%lld,%.10g,%d,%d,%.10g,%.10g,%d,%d,%d\n", k,
                     static_cast<long long>(m.step), m.tau, e.i, e.j, e.x, e.y,
                     (e.flags & kSliding) ? 1 : 0, (e.flags & kRolling) ? 1 : 0,
                     e.chain_pair ? 1 : 0);
      }
      for (std::int32_t p : m.scattered) {
        std::fprintf(scat.file(), "%d,%lld,%.10g,%d,%.10g,%.10g\n", k,
                     static_cast<long long>(m.step), m.tau, p, fr.x[p], fr.y[p]);
      }
      for (std::size_t b = 0; b < m.chain_speed_count.size(); ++b) {
        std::fprintf(speed.file(), "%d,%lld,%.10g,%zu,%.10g,%.10g,%d,%.10g,%.10g\n", k,
                     static_cast<long long>(m.step), m.tau, b,
                     static_cast<double>(b) * opt.bin_width,
                     static_cast<double>(b + 1) * opt.bin_width, m.chain_speed_count[b],
                     m.chain_speed_mean[b], m.chain_speed_max[b]);
      }
      step.push_back(static_cast<std::int32_t>(m.step));
      tau.push_back(m.tau);
      D.push_back(m.D);
      Dsec.insert(Dsec.end(), m.D_sector.begin(), m.D_sector.end());
      uw.push_back(m.u_w);
      eta.push_back(m.eta);
      sliding.push_back(m.sliding);
      rolling.push_back(m.rolling);
      scattered.push_back(static_cast<std::int32_t>(m.scattered.size()));
    }
    prop.close();
    fail.close();
    scat.close();
    speed.close();

    const hid_t gp = h5.group("/analysis/propagation");
    h5.ints(gp, "step", step);
    h5.doubles(gp, "tau", tau);
    h5.doubles(gp, "D", D);
    h5.doubles(gp, "D_sector", Dsec, 8);
    h5.doubles(gp, "u_w", uw);
    h5.doubles(gp, "eta", eta);
    h5.ints(gp, "sliding", sliding);
    h5.ints(gp, "rolling", rolling);
    h5.ints(gp, "scattered", scattered);
    h5.attr(gp, "impact_particle", im.particle);
    h5.attr(gp, "u_impact", im.u_impact);
    h5.attr(gp, "u_threshold", an.u_threshold());
    h5.attr(gp, "radius_of_gyration_m", an.radius_of_gyration());

    // Summary of the dynamics: final D, eta range over frames with stress.
    double eta_min = std::numeric_limits<double>::quiet_NaN(), eta_max = eta_min;
    for (double e : eta) {
      if (std::isnan(e)) continue;
      eta_min = std::isnan(eta_min) ? e : std::min(eta_min, e);
      eta_max = std::isnan(eta_max) ? e : std::max(eta_max, e);
    }
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  ", \"impact_particle\": %d, \"u_impact\": %s, \"impact_source\": %s, "
                  "\"u_threshold\": %s, \"tau_final\": %s, \"D_final\": %s, \"eta_min\": %s, "
                  "\"eta_max\": %s, \"scattered_final\": %d",
                  im.particle, json_number(im.u_impact).c_str(), json_string(im.source).c_str(),
                  json_number(an.u_threshold()).c_str(), json_number(tau.back()).c_str(),
                  json_number(D.back()).c_str(), json_number(eta_min).c_str(),
                  json_number(eta_max).c_str(), scattered.back());
    json_dynamic = buf;
    std::snprintf(buf, sizeof buf,
                  "impact: particle %d, u_impact = %.4g (%s), u_th = %.4g\n"
                  "  frames %d, tau %.4g .. %.4g, D final %.4g, eta %.3f .. %.3f, scattered %d\n",
                  im.particle, im.u_impact, im.source.c_str(), an.u_threshold(), frames,
                  tau.front(), tau.back(), D.back(), eta_min, eta_max, scattered.back());
    summary_dynamic = buf;
  }
  h5.close();

  // One JSON object (summary.json, and stdout with --json).
  char buf[2048];
  std::snprintf(
      buf, sizeof buf,
      "{\"record\": %s, \"particles\": %zu, \"frames\": %d, \"filling_fraction\": %s, "
      "\"coordination_all\": %s, \"coordination_no_rattlers\": %s, \"coordination_bulk\": %s, "
      "\"bulk_particles\": %d, \"rattlers\": %d, "
      "\"tessellation_rel_error\": %s, \"overlapping_quadron_fraction\": %s, "
      "\"particle_area_excess\": %s, \"nonpositive_area_count\": %d, "
      "\"nonpositive_signed_area_count\": %d, "
      "\"median_abs_trace\": %s, \"max_abs_trace\": %s, \"median_over_max_trace\": %s, "
      "\"p_trace_gt_100\": %s, \"trace_threshold\": %s, \"tail_scale\": %s, \"tail_ks\": %s, "
      "\"radius_of_gyration_m\": %s, \"radius_of_gyration_l0\": %s, \"sigma0\": %s, \"t0\": %s, "
      "\"v0\": %s, \"l0\": %s, \"components\": %d, \"void_cells\": %d",
      json_string(opt.record).c_str(), n, frames, json_number(s.filling_fraction).c_str(),
      json_number(s.coordination_all).c_str(), json_number(s.coordination_no_rattlers).c_str(),
      json_number(s.coordination_bulk).c_str(), s.bulk_particles, s.rattlers,
      json_number(t.tessellation_rel_error()).c_str(), json_number(t.overlap_fraction()).c_str(),
      json_number(t.particle_area_excess()).c_str(), t.nonpositive_area, t.nonpositive_signed_area,
      json_number(s.median_abs_trace).c_str(), json_number(s.max_abs_trace).c_str(),
      json_number(s.median_over_max).c_str(), json_number(s.p_trace_above).c_str(),
      json_number(opt.trace_threshold).c_str(), json_number(s.tail.scale).c_str(),
      json_number(s.tail.ks).c_str(), json_number(s.radius_of_gyration).c_str(),
      json_number(s.radius_of_gyration / units.l0).c_str(), json_number(units.sigma0).c_str(),
      json_number(units.t0).c_str(), json_number(units.v0).c_str(), json_number(units.l0).c_str(),
      t.components, t.void_cells);
  const std::string json = std::string(buf) + json_dynamic + "}";
  {
    std::FILE* f = std::fopen((out / "summary.json").string().c_str(), "w");
    if (!f) throw Error((out / "summary.json").string() + ": cannot open for writing");
    std::fprintf(f, "%s\n", json.c_str());
    if (std::fclose(f) != 0) throw Error((out / "summary.json").string() + ": write failed");
  }
  if (opt.json) {
    std::printf("%s\n", json.c_str());
    return json;
  }
  if (!opt.print) return json;
  std::printf("%s: %zu particles, %d frame%s -> %s\n", opt.record.c_str(), n, frames,
              frames == 1 ? "" : "s", out.string().c_str());
  std::printf("structure (frame 0):\n");
  std::printf("  filling fraction            %.4f\n", s.filling_fraction);
  std::printf("  coordination (no rattlers)  %.3f   (all: %.3f, rattlers: %d)\n",
              s.coordination_no_rattlers, s.coordination_all, s.rattlers);
  std::printf("  tessellation rel. error     %.2e   (overlapping quadrons: %.3f%% of area)\n",
              t.tessellation_rel_error(), 100 * t.overlap_fraction());
  std::printf(
      "  particles with area <= 0    %d   (signed quadron sums: %d; sum of areas %+.2f%%)\n",
      t.nonpositive_area, t.nonpositive_signed_area, 100 * t.particle_area_excess());
  std::printf("  |Tr(sigma0)| median / max   %.4g / %.4g = %.4f\n", s.median_abs_trace,
              s.max_abs_trace, s.median_over_max);
  std::printf("  P(|Tr| > %g)               %.4f   (tail scale %.4g, KS %.3f)\n",
              opt.trace_threshold, s.p_trace_above, s.tail.scale, s.tail.ks);
  std::printf("  R_g                         %.4g m = %.4g l0\n", s.radius_of_gyration,
              s.radius_of_gyration / units.l0);
  if (!summary_dynamic.empty()) std::printf("%s", summary_dynamic.c_str());
  return json;
}

}  // namespace

std::string analyze_record(const AnalyzeOptions& options) {
  AnalyzeOptions quiet = options;
  quiet.json = false;
  quiet.print = false;
  return run_analyze(quiet);
}

void add_analyze_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "analyze",
      "Quadron areas, particle stress, force chains and impact propagation measures of a record");
  auto opt = std::make_shared<Options>();
  cmd->add_option("record", opt->record, "Record (.h5) written by rubble run / form")->required();
  cmd->add_option("-o,--out", opt->out, "Output folder (default: <record>_analysis)");
  cmd->add_flag("--json", opt->json, "Print one JSON object instead of the summary");
  cmd->add_option("--alpha", opt->alpha, "D(tau): u_th = alpha * u_impact")
      ->check(number_in(0, 1, true))
      ->capture_default_str();
  cmd->add_option("--u-threshold", opt->u_threshold,
                  "D(tau): absolute u_th (v0 units), overrides --alpha")
      ->check(number_in(0, 1e12, true));
  cmd->add_option("--chain-fraction", opt->chain_fraction,
                  "Force chains: top fraction of pre-impact |Tr(sigma0)|")
      ->check(number_in(0, 0.999))
      ->capture_default_str();
  cmd->add_option("--s1", opt->s1, "eta: S1 = top fraction of pre-impact |Tr|")
      ->check(number_in(0.001, 1))
      ->capture_default_str();
  cmd->add_option("--s2", opt->s2, "eta: S2 = top fraction of dynamic shear max(|s12|, |s21|)")
      ->check(number_in(0.001, 1))
      ->capture_default_str();
  cmd->add_option("--window-t0", opt->window_t0, "u_w: T in t0 units")
      ->check(number_in(0, 1000, true))
      ->capture_default_str();
  cmd->add_option("--bin-width", opt->bin_width, "Chain speeds: distance bin width (l0 units)")
      ->check(number_in(0, 1e6, true))
      ->capture_default_str();
  cmd->add_option("--trace-threshold", opt->trace_threshold, "P(|Tr(sigma0)| > this)")
      ->check(number_in(0, 1e300))
      ->capture_default_str();
  cmd->add_option("--histogram-bins", opt->histogram_bins, "|Tr| histogram bins")
      ->check(integer_in(1, 100000))
      ->capture_default_str();
  cmd->add_option("--impact-particle", opt->impact_particle,
                  "Impacted particle (default: record attribute extra.impact.target, else guessed)")
      ->check(integer_in(0, 2147483647));
  cmd->add_option("--impact-direction", opt->impact_direction, "Impact direction X Y")
      ->expected(2)
      ->check(number_in(-1e300, 1e300));
  cmd->add_option("--u-impact", opt->u_impact, "Impact speed in v0 units")
      ->check(number_in(0, 1e12, true));
  cmd->callback([opt] { run_analyze(*opt); });
}

}  // namespace rubble::cli
