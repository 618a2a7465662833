// record_analysis.cpp — analyze_record(): a record's frames through the
// analysis of rubble/analysis.hpp (structure of frame 0, then the
// propagation over every frame), the pipeline behind `rubble analyze`.
#include "rubble/record_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "rubble/error.hpp"

namespace rubble {

namespace {

// The record's units, recomputed from the first frame if the record left
// them at their defaults (hand-made or foreign records).
Units units_of(const RecordReader& rec, const RecordFrame& first) {
  Units units = rec.meta().units;
  const bool default_units =
      units.l0 == 1 && units.t0 == 1 && units.sigma0 == 1 && units.g_bar == 1;
  if (default_units || !(units.sigma0 > 0) || !(units.t0 > 0)) {
    units = compute_units(first.x, first.y, rec.statics().radius, rec.statics().mass,
                          rec.meta().world.gravitational_constant);
  }
  return units;
}

// The impact: the options first, then the record's extra.impact.*, then a
// guess for what is still missing: the fastest particle of the first frame
// (of the first three) in which one particle moves much faster (100x) than
// the median.
ImpactRecord find_impact(const RecordAnalysisOptions& opt, const RecordReader& rec,
                         const Units& units, const RecordFrame& first, std::string& source) {
  ImpactRecord im;
  if (impact_of(rec.meta(), im)) {
    source = "record";
  } else {
    im.particle = -1;
  }
  if (!(im.u_impact > 0) && im.speed > 0) im.u_impact = im.speed / units.v0;
  if (rec.meta().extra.count("impact.time") == 0) im.time = first.time;

  if (opt.impact_particle >= 0) {
    im.particle = opt.impact_particle;
    source = "command line";
  }
  if (opt.impact_direction.size() == 2) {
    im.direction[0] = opt.impact_direction[0];
    im.direction[1] = opt.impact_direction[1];
  }
  if (opt.u_impact > 0) im.u_impact = opt.u_impact;

  const bool need_particle = im.particle < 0;
  const bool need_dir = im.direction[0] == 0 && im.direction[1] == 0;
  const bool need_speed = !(im.u_impact > 0);
  if (!(need_particle || need_dir || need_speed)) return im;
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
                     sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    if (!(speed[fastest] > 0) || speed[fastest] < 100 * median) continue;
    if (need_particle) im.particle = fastest;
    if (need_dir) {
      im.direction[0] = fr.vx[fastest];
      im.direction[1] = fr.vy[fastest];
    }
    if (need_speed) im.u_impact = speed[fastest] / units.v0;
    source = source.empty() ? "guessed from the velocities of frame " + std::to_string(k)
                            : source + " + guessed (frame " + std::to_string(k) + ")";
    break;
  }
  return im;
}

void summarise_structure(const StructureReport& r, const RecordAnalysis& a, AnalysisSummary& s) {
  const QuadronTessellation& t = r.tessellation;
  s.filling_fraction = r.filling_fraction;
  s.filling_fraction_hull = r.filling_fraction_hull;
  s.coordination_all = r.coordination_all;
  s.coordination_no_rattlers = r.coordination_no_rattlers;
  s.coordination_bulk = r.coordination_bulk;
  s.bulk_particles = r.bulk_particles;
  s.rattlers = r.rattlers;
  s.tessellation_rel_error = t.tessellation_rel_error();
  s.overlapping_quadron_fraction = t.overlap_fraction();
  s.particle_area_excess = t.particle_area_excess();
  s.nonpositive_area_count = t.nonpositive_area;
  s.nonpositive_signed_area_count = t.nonpositive_signed_area;
  s.median_abs_trace = r.median_abs_trace;
  s.max_abs_trace = r.max_abs_trace;
  s.median_over_max_trace = r.median_over_max;
  s.p_trace_gt_100 = r.p_trace_above;
  s.trace_threshold = a.options.trace_threshold;
  s.tail_scale = r.tail.scale;
  s.tail_ks = r.tail.ks;
  s.radius_of_gyration_m = r.radius_of_gyration;
  s.radius_of_gyration_l0 = r.radius_of_gyration / a.units.l0;
  s.sigma0 = a.units.sigma0;
  s.t0 = a.units.t0;
  s.v0 = a.units.v0;
  s.l0 = a.units.l0;
  s.components = t.components;
  s.void_cells = t.void_cells;
}

// The propagation over all frames (the first one is tau ~ 0).
void analyse_propagation(const RecordReader& rec, const PreImpact& pre, RecordAnalysis& a) {
  const RecordAnalysisOptions& opt = a.options;
  PropagationOptions po;
  po.alpha = opt.alpha;
  po.u_threshold = opt.u_threshold;
  po.window_t0 = opt.window_t0;
  po.s1_fraction = opt.s1;
  po.s2_fraction = opt.s2;
  po.bin_width = opt.bin_width;
  PropagationAnalyzer an(propagation_setup(pre, rec.meta().world.dt, a.impact.particle,
                                           a.impact.direction, a.impact.u_impact, a.impact.time),
                         po);
  QuadronTessellation scratch;
  std::vector<double> stress;
  const double scale = nondimensional_stress_scale(a.units);
  for (int k = 0; k < a.summary.frames; ++k) {
    const RecordFrame fr = k == 0 ? a.first : rec.frame(k);
    // Dynamic stress: the stored tensors, or from the frame's contacts.
    record_frame_stress(rec, fr, scale, scratch, stress);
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
    std::vector<double> at;
    at.reserve(2 * m.scattered.size());
    for (std::int32_t p : m.scattered) {
      at.push_back(fr.x[static_cast<std::size_t>(p)]);
      at.push_back(fr.y[static_cast<std::size_t>(p)]);
    }
    a.scattered_positions.push_back(std::move(at));
  }
  a.frames = an.frames();
  a.chain = an.chain();
  a.response_tau = an.response_tau();
  a.distance_ceiling = an.distance_ceiling();
  a.radius_of_gyration = an.radius_of_gyration();
  a.impact_x = an.impact_x();
  a.impact_y = an.impact_y();

  // Summary of the dynamics: final D, eta range over frames with stress.
  AnalysisSummary& s = a.summary;
  s.has_propagation = true;
  s.impact_particle = a.impact.particle;
  s.u_impact = a.impact.u_impact;
  s.u_threshold = an.u_threshold();
  s.tau_final = a.frames.back().tau;
  const PropagationAnalyzer::ResponseDelay delay = an.response_delay();
  s.response_delay = delay.delay;
  s.response_delay_bins = delay.bins;
  s.response_delay_chain_first = delay.bins_chain_first;
  s.D_final = a.frames.back().D;
  s.eta_min = s.eta_max = std::numeric_limits<double>::quiet_NaN();
  for (const FrameMetrics& m : a.frames) {
    if (std::isnan(m.eta)) continue;
    s.eta_min = std::isnan(s.eta_min) ? m.eta : std::min(s.eta_min, m.eta);
    s.eta_max = std::isnan(s.eta_max) ? m.eta : std::max(s.eta_max, m.eta);
  }
  s.scattered_final = static_cast<int>(a.frames.back().scattered.size());
}

}  // namespace

void recorded_stress(const std::string& label, bool has_contacts, std::span<const double> radius,
                     std::span<const double> inertia, const RecordFrame& frame, double scale,
                     QuadronTessellation& scratch, std::vector<double>& out) {
  out.resize(4 * frame.x.size());
  if (!frame.stress.empty()) {
    for (std::size_t q = 0; q < out.size(); ++q) out[q] = frame.stress[q] * scale;
    return;
  }
  if (!has_contacts) {
    throw Error(label +
                ": the stress needs stress or contacts in the record (scenario [output] fields)");
  }
  compute_quadrons(frame.x, frame.y, radius, frame.contacts, scratch);
  particle_stress({radius, inertia, frame.omega, frame.torque, frame.contacts}, scratch.area, scale,
                  out);
}

void record_frame_stress(const RecordReader& rec, const RecordFrame& frame, double scale,
                         QuadronTessellation& scratch, std::vector<double>& out) {
  const RecordStatic& st = rec.statics();
  recorded_stress(rec.path(), rec.fields().contacts, st.radius, st.inertia, frame, scale, scratch,
                  out);
}

RecordAnalysis analyze_record(const std::string& path, const RecordAnalysisOptions& options) {
  const RecordReader rec(path);
  RecordAnalysis a;
  a.options = options;
  a.summary.record = path;
  a.summary.frames = rec.frame_count();
  if (a.summary.frames < 1) throw Error(path + ": the record holds no frame");
  if (!rec.fields().contacts) {
    throw Error(path + ": the record has no contacts; write it with [output] contacts = true");
  }
  a.statics = rec.statics();
  a.summary.particles = static_cast<int>(a.statics.radius.size());
  a.first = rec.frame(0);
  a.units = units_of(rec, a.first);

  // Pre-impact structure (frame 0).
  const RecordFrame& f0 = a.first;
  const RecordStatic& st = a.statics;
  PreImpact pre = pre_impact(
      StructureInput{f0.x, f0.y, st.radius, st.mass, st.inertia, f0.omega, f0.torque, f0.contacts,
                     a.units},
      StructureOptions{options.chain_fraction, options.trace_threshold, options.histogram_bins});
  summarise_structure(pre.structure, a, a.summary);

  if (a.summary.frames > 1) {
    a.impact = find_impact(options, rec, a.units, a.first, a.summary.impact_source);
    if (a.impact.particle < 0 || !(a.impact.u_impact > 0) ||
        (a.impact.direction[0] == 0 && a.impact.direction[1] == 0)) {
      throw Error(path +
                  ": cannot tell the impact; give --impact-particle, --impact-direction and "
                  "--u-impact");
    }
    analyse_propagation(rec, pre, a);
  }
  // The propagation's setup pointed into `pre`; it is done with it.
  a.structure = std::move(pre.structure);
  return a;
}

}  // namespace rubble
