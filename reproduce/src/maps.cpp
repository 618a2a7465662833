// maps.cpp — the reproduction's layered maps: the pre-impact
// structure (Fig. 2a), speed over Tr(sigma0) (Fig. 2b-d and the movie), the
// interior impacts (Fig. 5), the force chains (Fig. 7b) and the boulder and
// power-law panels (Fig. 9, 10).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "draw.hpp"
#include "rubble/error.hpp"
#include "rubble/render/record_render.hpp"

namespace rubble::reproduce::figures {

namespace fs = std::filesystem;
using render::Image;
using render::Rgba;

namespace {

// The layer options of a case's tiled panels: the panel size, a camera on
// the pre-impact aggregate (so that the panels line up) and the speed
// layer's threshold.
render::LayerOptions panel_options(const FigureSet& set, const CaseResult& c,
                                   const RecordReader& rec, double speed_threshold) {
  render::LayerOptions opt;
  opt.width = set.pw;
  opt.height = set.ph;
  opt.camera = aggregate_camera(c, rec, set.pw, set.ph);
  opt.speed_threshold = speed_threshold;
  return opt;
}

// The pre-impact frame of a case with `marks` drawn over its layers (under
// the title and colour bar, the scene's last list), saved as `file`.
void save_marked_map(render::Renderer& r, const CaseResult& c, const RecordReader& rec,
                     const std::vector<std::string>& layers, const render::LayerOptions& opt,
                     render::DrawList marks, const FigureOptions& o, const std::string& file) {
  FrameBuf b;
  render::LayerInputs in = frame_inputs(c, rec, 0, b);
  in.tau = NAN;
  render::Scene scene = render::build_layers(layers, in, opt);
  scene.lists.insert(scene.lists.end() - 1, std::move(marks));
  save(r.render(scene), o, file);
}

}  // namespace

Figure fig_pre_impact(render::Renderer& r, const CaseResult& a,
                      const std::vector<const CaseResult*>& interior, const FigureOptions& o) {
  const RecordReader rec(a.record);
  render::LayerOptions opt;
  opt.width = o.width;
  opt.height = o.height;
  opt.title = "(a) pre-impact Tr(sigma0)";
  const double l0 = a.units.l0;
  render::DrawList marks;
  marks.name = "interior impacts";
  auto label = [&](double x, double y, const std::string& t) {
    render::Text tx;
    tx.x = static_cast<float>(x);
    tx.y = static_cast<float>(y);
    tx.text = t;
    tx.size_px = static_cast<float>(o.height) / 30;
    tx.color = kYellow;
    tx.halign = render::HAlign::Center;
    tx.valign = render::VAlign::Middle;
    marks.texts.push_back(tx);
  };
  const double len = 5 * l0;
  label(a.impact_x - 0.9 * l0, a.impact_y + 1.2 * l0, "I");
  label(a.impact_x + a.impact_dir[0] * (len + 0.8 * l0),
        a.impact_y + a.impact_dir[1] * (len + 0.8 * l0), "a");
  const char* names[] = {"b", "c", "d"};
  for (std::size_t k = 0; k < interior.size(); ++k) {
    const CaseResult* c = interior[k];
    if (!c) continue;
    const auto p = static_cast<std::size_t>(c->impact_particle);
    const double rad = rec.statics().radius[p];
    if (k == 0 || !interior[0]) {
      render::Circle ring;
      ring.x = static_cast<float>(c->impact_x);
      ring.y = static_cast<float>(c->impact_y);
      ring.radius = static_cast<float>(1.5 * rad);
      ring.fill = Rgba{0, 0, 0, 0};
      ring.outline = kYellow;
      ring.outline_width = static_cast<float>(0.3 * rad);
      marks.circles.push_back(ring);
      label(c->impact_x - 1.1 * l0, c->impact_y + 1.3 * l0, "II");
    }
    const double x1 = c->impact_x + c->impact_dir[0] * len,
                 y1 = c->impact_y + c->impact_dir[1] * len;
    render::add_arrow(marks, static_cast<float>(c->impact_x), static_cast<float>(c->impact_y),
                      static_cast<float>(x1), static_cast<float>(y1), static_cast<float>(0.12 * l0),
                      static_cast<float>(0.8 * l0), static_cast<float>(0.6 * l0), kYellow,
                      static_cast<float>(0.5 * l0), static_cast<float>(0.35 * l0));
    label(c->impact_x + c->impact_dir[0] * (len + 0.8 * l0),
          c->impact_y + c->impact_dir[1] * (len + 0.8 * l0), names[k]);
  }
  save_marked_map(r, a, rec, {"stress0", "impact"}, opt, std::move(marks), o,
                  "fig2a_pre_impact_stress.png");
  const StructureReport& s = a.structure;
  return {"fig2a_pre_impact_stress.png", "Pre-impact Tr(sigma0) with impacts a-d",
          "Bright chains carry the load: |Tr(sigma0)| median " + fmt("%.3g", s.median_abs_trace) +
              ", max " + fmt("%.3g", s.max_abs_trace) +
              "; particle I (surface, impact a) and II (interior chain particle, impacts b-d) "
              "are ringed."};
}

// Fig. 2b-d: speed over Tr(sigma0) for u = 10, and the movie.
void fig_speed_u10(FigureSet& set) {
  if (!set.u10) return;
  const CaseResult& u10 = *set.u10;
  const RecordReader rec(u10.record);
  const render::LayerOptions opt = panel_options(set, u10, rec, 0.01);
  std::vector<Image> panels;
  std::string reading;
  const double taus[] = {2.65e-4, 1.59e-3, 2.92e-3};
  const char* tl[] = {"(b)", "(c)", "(d)"};
  for (int q = 0; q < 3; ++q) {
    const int k = nearest_frame(u10, taus[q]);
    panels.push_back(draw_frame(set.r, u10, rec, k, {"stress0", "speed", "impact"}, opt, tl[q]));
    const FrameMetrics& m = u10.metrics[static_cast<std::size_t>(k)];
    reading += (q ? "; " : "") + std::string("tau ") + fmt("%.3g", m.tau) + ": " +
               std::to_string(m.moving) + " moving, " + chain_share(m);
  }
  save(tile(panels, 3), set.o, "fig2bcd_speed_u10.png");
  set.figs.push_back({"fig2bcd_speed_u10.png", "Speed over Tr(sigma0), impact a, u = 10",
                      "Share of the moving particles (u > 0.01, impacted one excluded) that are "
                      "force-chain particles, and the share chance gives (chain labels shuffled "
                      "among particles at the same distance from the impact): " +
                          reading + "."});
  render::RenderJob job;
  job.name = "bidisp_u10";
  job.layers = {"stress0", "speed", "impact"};
  job.png = false;
  job.movie = true;
  job.width = 960;
  job.height = 540;
  job.fps = 15;
  job.u_threshold = 0.01;
  job.overwrite = true;  // reproduce rewrites its own figures
  const render::RenderOutputs mo = render::render_record(u10.record, job, set.o.out_dir);
  if (set.o.log) set.o.log("  wrote bidisp_u10.mp4 (" + std::to_string(mo.frames) + " frames)");
  set.figs.push_back({"bidisp_u10.mp4", "Movie of the u = 10 surface impact",
                      "The whole propagation (" + std::to_string(mo.frames) +
                          " frames, 15 frames/s), speed over Tr(sigma0) as in the paper's "
                          "supplemental bidisp_u10.mp4."});

  // Fig. 4: the 2 x 3 stress / failure panel at tau = 2.92e-3.
  const int k = nearest_frame(u10, 2.92e-3);
  const std::vector<std::pair<std::vector<std::string>, std::string>> specs{
      {{"stress"}, "(a) Tr(sigma)"},
      {{"stress0", "shear12"}, "(b) |sigma12|"},
      {{"stress0", "shear21"}, "(c) |sigma21|"},
      {{"stress0", "sliding"}, "(d) sliding"},
      {{"stress0", "rolling"}, "(e) rolling"},
      {{"chains", "scattered"}, "(f) scattered"}};
  panels.clear();
  for (const auto& [layers, title] : specs) {
    panels.push_back(draw_frame(set.r, u10, rec, k, layers, opt, title));
  }
  save(tile(panels, 3), set.o, "fig3_stress_failures_u10.png");
  const FrameMetrics& m = u10.metrics[static_cast<std::size_t>(k)];
  const int fails = static_cast<int>(m.failures.size());
  set.figs.push_back(
      {"fig3_stress_failures_u10.png", "Dynamic stress, shear, failures and scattered particles",
       "At tau " + fmt("%.3g", m.tau) + ": eta = " + fmt("%.2f", m.eta) +
           " of the top-30% shear "
           "particles are chain particles; " +
           std::to_string(m.sliding) + " sliding and " + std::to_string(m.rolling) +
           " rolling failures, " +
           (fails > 0 ? fmt("%.0f%%", 100.0 * m.failures_chain_pair / fails) : std::string("-")) +
           " of them between a chain and a non-chain particle; " +
           std::to_string(m.scattered.size()) + " scattered particles."});
}

// Fig. 5: interior impacts b, c, d at tau = 6.63e-4, zoomed on particle II.
void fig_interior(FigureSet& set) {
  if (!set.ib && !set.ic && !set.id) return;
  const CaseResult* ref = set.ic ? set.ic : (set.ib ? set.ib : set.id);
  const RecordReader rec0(ref->record);
  const double h = std::max(0.6 * ref->radius_of_gyration, 8 * ref->units.l0);
  const int pw = set.pw, ph = set.ph;
  render::LayerOptions opt;
  opt.width = pw;
  opt.height = ph;
  opt.camera = render::fit_camera(ref->impact_x - h, ref->impact_y - h, ref->impact_x + h,
                                  ref->impact_y + h, pw, ph, 0, 0, 0.86 * pw, ph, 0.02);
  opt.speed_threshold = 0.01;
  std::vector<Image> panels;
  panels.push_back(draw_frame(set.r, *ref, rec0, 0, {"stress0", "impact", "sectors"}, opt,
                              "(a) sectors around II"));
  std::string reading;
  const std::vector<std::pair<const CaseResult*, std::string>> list{
      {set.ib, "(b) 0 deg"}, {set.ic, "(c) -60 deg"}, {set.id, "(d) -90 deg"}};
  for (const auto& [c, title] : list) {
    if (!c) continue;
    const RecordReader rec(c->record);
    const int k = nearest_frame(*c, 6.63e-4);
    panels.push_back(
        draw_frame(set.r, *c, rec, k, {"stress0", "speed", "velocity", "impact"}, opt, title));
    const FrameMetrics& m = c->metrics[static_cast<std::size_t>(k)];
    reading += std::string(reading.empty() ? "" : "; ") + title.substr(4) +
               ": D = " + fmt("%.3f", m.D) + ", movers " + chain_share(m);
  }
  save(tile(panels, 2), set.o, "fig4_interior_bcd.png");
  set.figs.push_back(
      {"fig4_interior_bcd.png", "Interior impacts b, c, d at tau = 6.63e-4",
       "Green arrows: particle velocities; share of the moving particles on force chains "
       "(chance level 50%) and D at tau 6.63e-4: " +
           reading + "."});
}

// Fig. 7b: force-chain particles with particle I.
void fig_chains(FigureSet& set) {
  if (!set.base) return;
  const CaseResult& base = *set.base;
  const RecordReader rec(base.record);
  render::LayerOptions opt;
  opt.width = set.pw;
  opt.height = set.ph;
  opt.title = "(b) chains (|Tr| > median), I in red";
  render::DrawList mark;
  mark.name = "particle I";
  render::Circle c;
  c.x = static_cast<float>(base.impact_x);
  c.y = static_cast<float>(base.impact_y);
  c.radius =
      static_cast<float>(rec.statics().radius[static_cast<std::size_t>(base.impact_particle)]);
  c.fill = Rgba{1, 0, 0, 1};
  mark.circles.push_back(c);
  save_marked_map(set.r, base, rec, {"chains"}, opt, std::move(mark), set.o, "fig7b_chains.png");
  int n_chain = 0;
  for (std::uint8_t v : base.chain) n_chain += v;
  set.figs.push_back({"fig7b_chains.png", "Force-chain particles (|Tr(sigma0)| above the median)",
                      std::to_string(n_chain) + " chain particles; median/max of |Tr| = " +
                          fmt("%.3f", base.structure.median_over_max) + " (paper 0.054)."});
}

// Fig. 9 and 10: boulder and power-law cases, speed and shear panels.
void fig_composites(FigureSet& set) {
  const struct {
    const char* key;
    const char* file;
    const char* title;
    double t1, t2;
  } composites[] = {
      {"boulder_u021", "fig9_boulder.png", "Boulder impact (40 m), u = 0.21", 1.37e-3, 4.38e-3},
      {"powerlaw_u464", "fig10_powerlaw.png", "Power-law aggregate, u = 4.64", 8.0e-4, 2.67e-3}};
  for (const auto& cs : composites) {
    const CaseResult* c = find_ran(set.cases, cs.key);
    if (!c) continue;
    const RecordReader rec(c->record);
    const render::LayerOptions opt = panel_options(set, *c, rec, 0.0025);
    const int k1 = nearest_frame(*c, cs.t1), k2 = nearest_frame(*c, cs.t2);
    std::vector<Image> panels{
        draw_frame(set.r, *c, rec, 0, {"stress0", "impact"}, opt, "(a) Tr(sigma0)"),
        draw_frame(set.r, *c, rec, k1, {"stress0", "speed", "impact"}, opt, "(b) speed"),
        draw_frame(set.r, *c, rec, k2, {"stress0", "speed", "impact"}, opt, "(c) speed"),
        draw_frame(set.r, *c, rec, k2, {"stress0", "shear12"}, opt, "(d) |sigma12|")};
    save(tile(panels, 2), set.o, cs.file);
    const FrameMetrics& m = c->metrics[static_cast<std::size_t>(k2)];
    set.figs.push_back({cs.file, cs.title,
                        std::string(c->note.empty() ? "" : "(" + c->note + ") ") + "At tau " +
                            fmt("%.3g", m.tau) + ": D = " + fmt("%.3f", m.D) + ", movers " +
                            chain_share(m) + ", eta = " + fmt("%.2f", m.eta) + "."});
  }
}

}  // namespace rubble::reproduce::figures
