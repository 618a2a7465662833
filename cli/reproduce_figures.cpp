// reproduce_figures.cpp — the paper's figures from the reproduction's records
// and metrics: layered maps (tiled into panels), plots and the movie. Each
// figure comes with a one-line reading computed from the same data.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>

#include "record_render.hpp"
#include "reproduce.hpp"
#include "rubble/error.hpp"
#include "rubble/record.hpp"
#include "rubble/render/image.hpp"
#include "rubble/render/layers.hpp"
#include "rubble/render/plot.hpp"
#include "rubble/render/renderer.hpp"

namespace rubble::cli::reproduce {

namespace fs = std::filesystem;
using render::Image;
using render::Rgba;

namespace {

constexpr Rgba kYellow{1.0f, 0.85f, 0.1f, 1};
constexpr Rgba kWhiteBg{1, 1, 1, 1};

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

const CaseResult* find(const std::vector<CaseResult>& cases, const std::string& key) {
  for (const CaseResult& c : cases) {
    if (c.spec.key == key && c.ran) return &c;
  }
  return nullptr;
}

// One recorded frame with the layer inputs derived from it.
struct FrameBuf {
  RecordFrame f;
  std::vector<double> stress_nd;
  std::vector<render::ContactPair> pairs;
};

render::LayerInputs frame_inputs(const CaseResult& c, const RecordReader& rec, int k, FrameBuf& b) {
  b.f = rec.frame(k);
  const RecordStatic& st = rec.statics();
  const double scale = 1.0 / c.units.sigma0;
  b.stress_nd.resize(b.f.stress.size());
  for (std::size_t q = 0; q < b.f.stress.size(); ++q) b.stress_nd[q] = b.f.stress[q] * scale;
  b.pairs.clear();
  for (const Contact& ct : b.f.contacts) b.pairs.push_back({ct.i, ct.j, ct.flags});
  render::LayerInputs in;
  in.x = b.f.x;
  in.y = b.f.y;
  in.radius = st.radius;
  in.vx = b.f.vx;
  in.vy = b.f.vy;
  in.stress0 = c.structure.trace;
  in.stress = b.stress_nd;
  in.contacts = b.pairs;
  if (!b.f.coordination.empty()) in.coordination = b.f.coordination;
  in.chain = c.chain;
  in.impact = render::ImpactMark{c.impact_particle, c.impact_dir[0], c.impact_dir[1]};
  in.tau = b.f.time / c.units.t0;
  in.v0 = c.units.v0;
  return in;
}

// Draws the named layers of frame k of a case.
Image draw_frame(render::Renderer& r, const CaseResult& c, const RecordReader& rec, int k,
                 const std::vector<std::string>& layers, render::LayerOptions opt,
                 const std::string& title) {
  FrameBuf b;
  const render::LayerInputs in = frame_inputs(c, rec, k, b);
  opt.title = title;
  const render::Scene scene = render::build_layers(layers, in, opt);
  return r.render(scene);
}

// A camera fitted to the pre-impact aggregate (shared by a case's frames so
// panels line up).
render::Camera aggregate_camera(const CaseResult& c, const RecordReader& rec, int w, int h) {
  FrameBuf b;
  const render::LayerInputs in = frame_inputs(c, rec, 0, b);
  render::LayerOptions opt;
  opt.width = w;
  opt.height = h;
  const std::vector<std::string> layers{"stress0"};
  return render::build_layers(layers, in, opt).camera;
}

void save(const Image& img, const FigureOptions& o, const std::string& file) {
  render::write_png(img, (fs::path(o.out_dir) / file).string());
  if (o.log) o.log("  wrote " + file);
}

Image tile(const std::vector<Image>& panels, int cols) {
  return render::tile_images(panels, cols, 6, Rgba{0.15f, 0.15f, 0.15f, 1});
}

Image draw_plot(render::Renderer& r, render::PlotSpec spec, const FigureOptions& o) {
  spec.width = o.plot_width;
  spec.height = o.plot_height;
  return r.render(render::build_plot(spec));
}

// "S% on chains (chance C%)": the share of the movers (impacted one
// excluded) that are force-chain particles and the share chance gives at
// the same distances from the impact (FrameMetrics).
std::string chain_share(const FrameMetrics& m) {
  if (m.moving_response == 0) return "no movers";
  return fmt("%.0f%%", 100.0 * m.moving_chain / m.moving_response) + " of " +
         std::to_string(m.moving_response) + " on chains (chance " +
         fmt("%.0f%%", 100.0 * m.moving_chain_chance / m.moving_response) + ")";
}

// Minimum of eta over the frames after the impact (NaN if none).
double eta_min(const CaseResult& c) {
  double m = NAN;
  for (const FrameMetrics& f : c.metrics) {
    if (f.tau <= 0 || std::isnan(f.eta)) continue;
    m = std::isnan(m) ? f.eta : std::min(m, f.eta);
  }
  return m;
}

// The pre-impact map (paper Fig. 2a): Tr(sigma0), particles I and II ringed,
// impact arrows a (on I) and b, c, d (on II).
Figure fig_pre_impact(render::Renderer& r, const CaseResult& a,
                      const std::vector<const CaseResult*>& interior, const FigureOptions& o) {
  const RecordReader rec(a.record);
  render::LayerOptions opt;
  opt.width = o.width;
  opt.height = o.height;
  FrameBuf b;
  render::LayerInputs in = frame_inputs(a, rec, 0, b);
  in.tau = NAN;
  opt.title = "(a) pre-impact Tr(sigma0)";
  const std::vector<std::string> layers{"stress0", "impact"};
  render::Scene scene = render::build_layers(layers, in, opt);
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
  scene.lists.insert(scene.lists.end() - 1, marks);
  save(r.render(scene), o, "fig2a_pre_impact_stress.png");
  const StructureReport& s = a.structure;
  return {"fig2a_pre_impact_stress.png", "Pre-impact Tr(sigma0) with impacts a-d",
          "Bright chains carry the load: |Tr(sigma0)| median " + fmt("%.3g", s.median_abs_trace) +
              ", max " + fmt("%.3g", s.max_abs_trace) +
              "; particle I (surface, impact a) and II (interior chain particle, impacts b-d) "
              "are ringed."};
}

}  // namespace

double D_at(const CaseResult& c, double tau) {
  const auto& m = c.metrics;
  if (m.empty()) return NAN;
  if (tau <= m.front().tau) return m.front().D;
  for (std::size_t k = 1; k < m.size(); ++k) {
    if (m[k].tau >= tau) {
      const double w = (tau - m[k - 1].tau) / (m[k].tau - m[k - 1].tau);
      return m[k - 1].D + w * (m[k].D - m[k - 1].D);
    }
  }
  return m.back().D;
}

Efficiency propagation_efficiency(const CaseResult& c, double tau_rise, double plateau_lo,
                                  double plateau_hi) {
  Efficiency e;
  e.rise_slope = D_at(c, tau_rise) / tau_rise;
  double sum = 0;
  int n = 0;
  for (const FrameMetrics& f : c.metrics) {
    if (f.tau >= plateau_lo && f.tau <= plateau_hi) {
      sum += f.D;
      ++n;
    }
  }
  e.plateau = n > 0 ? sum / n : NAN;
  return e;
}

std::vector<Figure> draw_figures(const std::vector<CaseResult>& cases, const ChainStudy& chain,
                                 const FigureOptions& o) {
  std::vector<Figure> figs;
  render::Renderer r(o.width, o.height);
  const int pw = o.width * 5 / 8, ph = o.height * 5 / 8;  // tiled panels
  const CaseResult* u1 = find(cases, "bidisp_u1");
  const CaseResult* u10 = find(cases, "bidisp_u10");
  const CaseResult* u100 = find(cases, "bidisp_u100");
  const CaseResult* u1000 = find(cases, "bidisp_u1000");
  const CaseResult* ib = find(cases, "interior_b");
  const CaseResult* ic = find(cases, "interior_c");
  const CaseResult* id = find(cases, "interior_d");
  const std::vector<const CaseResult*> magnitudes{u1, u10, u100, u1000};
  const char* mag_labels[] = {"u = 1", "u = 10", "u = 100", "u = 1000"};

  // Fig. 2a and the |Tr| distribution come from the aggregate of case a.
  const CaseResult* base = u10 ? u10 : u1;
  if (base) figs.push_back(fig_pre_impact(r, *base, {ib, ic, id}, o));

  // Fig. 2b-d: speed over Tr(sigma0) for u = 10, and the movie.
  if (u10) {
    const RecordReader rec(u10->record);
    render::LayerOptions opt;
    opt.width = pw;
    opt.height = ph;
    opt.camera = aggregate_camera(*u10, rec, pw, ph);
    opt.speed_threshold = 0.01;
    std::vector<Image> panels;
    std::string reading;
    const double taus[] = {2.65e-4, 1.59e-3, 2.92e-3};
    const char* tl[] = {"(b)", "(c)", "(d)"};
    for (int q = 0; q < 3; ++q) {
      const int k = nearest_frame(*u10, taus[q]);
      panels.push_back(draw_frame(r, *u10, rec, k, {"stress0", "speed", "impact"}, opt, tl[q]));
      const FrameMetrics& m = u10->metrics[static_cast<std::size_t>(k)];
      reading += (q ? "; " : "") + std::string("tau ") + fmt("%.3g", m.tau) + ": " +
                 std::to_string(m.moving) + " moving, " + chain_share(m);
    }
    save(tile(panels, 3), o, "fig2bcd_speed_u10.png");
    figs.push_back({"fig2bcd_speed_u10.png", "Speed over Tr(sigma0), impact a, u = 10",
                    "Share of the moving particles (u > 0.01, impacted one excluded) that are "
                    "force-chain particles, and the share chance gives (chain labels shuffled "
                    "among particles at the same distance from the impact): " +
                        reading + "."});
    RenderJob job;
    job.name = "bidisp_u10";
    job.layers = {"stress0", "speed", "impact"};
    job.png = false;
    job.movie = true;
    job.width = 960;
    job.height = 540;
    job.fps = 15;
    job.u_threshold = 0.01;
    const RenderOutputs mo = render_record(u10->record, job, o.out_dir);
    if (o.log) o.log("  wrote bidisp_u10.mp4 (" + std::to_string(mo.frames) + " frames)");
    figs.push_back({"bidisp_u10.mp4", "Movie of the u = 10 surface impact",
                    "The whole propagation (" + std::to_string(mo.frames) +
                        " frames, 15 frames/s), speed over Tr(sigma0) as in the paper's "
                        "supplemental bidisp_u10.mp4."});

    // Fig. 4: the 2 x 3 stress / failure panel at tau = 2.92e-3.
    const int k = nearest_frame(*u10, 2.92e-3);
    const std::vector<std::pair<std::vector<std::string>, std::string>> specs{
        {{"stress"}, "(a) Tr(sigma)"},
        {{"stress0", "shear12"}, "(b) |sigma12|"},
        {{"stress0", "shear21"}, "(c) |sigma21|"},
        {{"stress0", "sliding"}, "(d) sliding"},
        {{"stress0", "rolling"}, "(e) rolling"},
        {{"chains", "scattered"}, "(f) scattered"}};
    panels.clear();
    for (const auto& [layers, title] : specs) {
      panels.push_back(draw_frame(r, *u10, rec, k, layers, opt, title));
    }
    save(tile(panels, 3), o, "fig3_stress_failures_u10.png");
    const FrameMetrics& m = u10->metrics[static_cast<std::size_t>(k)];
    const int fails = static_cast<int>(m.failures.size());
    figs.push_back(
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
  if (ib || ic || id) {
    const CaseResult* ref = ic ? ic : (ib ? ib : id);
    const RecordReader rec0(ref->record);
    const double h = std::max(0.6 * ref->radius_of_gyration, 8 * ref->units.l0);
    render::LayerOptions opt;
    opt.width = pw;
    opt.height = ph;
    opt.camera = render::fit_camera(ref->impact_x - h, ref->impact_y - h, ref->impact_x + h,
                                    ref->impact_y + h, pw, ph, 0, 0, 0.86 * pw, ph, 0.02);
    opt.speed_threshold = 0.01;
    std::vector<Image> panels;
    panels.push_back(draw_frame(r, *ref, rec0, 0, {"stress0", "impact", "sectors"}, opt,
                                "(a) sectors around II"));
    std::string reading;
    const std::vector<std::pair<const CaseResult*, std::string>> list{
        {ib, "(b) 0 deg"}, {ic, "(c) -60 deg"}, {id, "(d) -90 deg"}};
    for (const auto& [c, title] : list) {
      if (!c) continue;
      const RecordReader rec(c->record);
      const int k = nearest_frame(*c, 6.63e-4);
      panels.push_back(
          draw_frame(r, *c, rec, k, {"stress0", "speed", "velocity", "impact"}, opt, title));
      const FrameMetrics& m = c->metrics[static_cast<std::size_t>(k)];
      reading += std::string(reading.empty() ? "" : "; ") + title.substr(4) +
                 ": D = " + fmt("%.3f", m.D) + ", movers " + chain_share(m);
    }
    save(tile(panels, 2), o, "fig4_interior_bcd.png");
    figs.push_back(
        {"fig4_interior_bcd.png", "Interior impacts b, c, d at tau = 6.63e-4",
         "Green arrows: particle velocities; share of the moving particles on force chains "
         "(chance level 50%) and D at tau 6.63e-4: " +
             reading + "."});
  }

  // Fig. 6a: D per sector for case c.
  if (ic) {
    render::PlotSpec p;
    p.title = "D per sector, impact c (u = 1)";
    p.x.label = "tau";
    p.y.label = "D";
    p.legend_corner = render::PlotSpec::Corner::TopLeft;
    for (int s = 0; s < 8; ++s) {
      render::Series se;
      se.label = "sector " + std::to_string(s + 1);
      se.color = render::series_color(s);
      for (const FrameMetrics& f : ic->metrics) {
        se.x.push_back(f.tau);
        se.y.push_back(f.D_sector[static_cast<std::size_t>(s)]);
      }
      p.series.push_back(se);
    }
    // Which sector responds first: the first to pass D = 0.05.
    int first = -1;
    double t_first = 0;
    for (const FrameMetrics& f : ic->metrics) {
      for (int s = 0; s < 8 && first < 0; ++s) {
        if (f.D_sector[static_cast<std::size_t>(s)] > 0.05) {
          first = s;
          t_first = f.tau;
        }
      }
      if (first >= 0) break;
    }
    save(draw_plot(r, p, o), o, "fig5a_D_sectors_c.png");
    const FrameMetrics& last = ic->metrics.back();
    const auto lead = std::max_element(last.D_sector.begin(), last.D_sector.end());
    figs.push_back({"fig5a_D_sectors_c.png", "D(tau) per sector, impact c",
                    (first >= 0 ? "Sector " + std::to_string(first + 1) +
                                      " passes D = 0.05 first (tau " + fmt("%.3g", t_first) + ")"
                                : std::string("No sector passes D = 0.05")) +
                        "; at the end sector " + std::to_string(lead - last.D_sector.begin() + 1) +
                        " leads with D = " + fmt("%.3f", *lead) +
                        " (paper: sector 5 first, then 4)."});
  }

  // Fig. 6b: D(tau) for cases a-d at u = 1.
  {
    render::PlotSpec p;
    p.title = "D(tau), u = 1";
    p.x.label = "tau";
    p.y.label = "D";
    p.legend_corner = render::PlotSpec::Corner::TopLeft;
    const std::vector<std::pair<const CaseResult*, std::string>> list{
        {u1, "a"}, {ib, "b"}, {ic, "c"}, {id, "d"}};
    int k = 0;
    std::string reading;
    for (const auto& [c, name] : list) {
      ++k;
      if (!c) continue;
      render::Series se;
      se.label = name;
      se.color = render::series_color(k - 1);
      for (const FrameMetrics& f : c->metrics) {
        if (f.tau > 4.0e-3 * o.time_scale + 1e-12) break;
        se.x.push_back(f.tau);
        se.y.push_back(f.D);
      }
      p.series.push_back(se);
      const double ts = o.time_scale;
      const Efficiency e = propagation_efficiency(*c, 2e-3 * ts, 3e-3 * ts, 4e-3 * ts);
      reading += std::string(reading.empty() ? "" : "; ") + name + " " + fmt("%.1f", e.rise_slope) +
                 " / " + fmt("%.3f", e.plateau);
    }
    if (!p.series.empty()) {
      save(draw_plot(r, p, o), o, "fig5b_D_cases.png");
      figs.push_back({"fig5b_D_cases.png", "D(tau) for impacts a-d",
                      "Rise slope D(2e-3)/2e-3 and plateau (mean D over tau 3e-3..4e-3): " +
                          reading + " (paper: b > c > a > d)."});
    }
  }

  // Fig. 7a: u_w(tau) and Fig. 8: eta(tau) for the four magnitudes.
  {
    render::PlotSpec pu, pe;
    pu.title = "u_w(tau), impact a";
    pu.x.label = "tau";
    pu.y.label = "u_w";
    pe.title = "eta(tau), impact a";
    pe.x.label = "tau";
    pe.y.label = "eta";
    pe.y.lo = 0;
    pe.y.hi = 1.05;
    pe.legend_corner = render::PlotSpec::Corner::BottomRight;
    std::string ru, re;
    for (std::size_t q = 0; q < magnitudes.size(); ++q) {
      const CaseResult* c = magnitudes[q];
      if (!c) continue;
      render::Series su, sv;
      su.label = sv.label = mag_labels[q];
      su.color = sv.color = render::series_color(static_cast<int>(q));
      double peak = 0;
      for (const FrameMetrics& f : c->metrics) {
        su.x.push_back(f.tau);
        su.y.push_back(f.u_w);
        if (std::isfinite(f.u_w)) peak = std::max(peak, f.u_w);
        if (f.tau > 0) {
          sv.x.push_back(f.tau);
          sv.y.push_back(f.eta);
        }
      }
      pu.series.push_back(su);
      pe.series.push_back(sv);
      ru += std::string(ru.empty() ? "" : ", ") + mag_labels[q] + ": " + fmt("%.0f", peak);
      re += std::string(re.empty() ? "" : ", ") + mag_labels[q] + ": " +
            fmt("%.0f%%", 100 * eta_min(*c));
    }
    if (!pu.series.empty()) {
      save(draw_plot(r, pu, o), o, "fig6a_uw.png");
      figs.push_back(
          {"fig6a_uw.png", "Propagation speed u_w(tau)",
           "u_w falls fast after the impact and the curves converge; peak u_w " + ru + "."});
      save(draw_plot(r, pe, o), o, "fig8_eta.png");
      figs.push_back({"fig8_eta.png", "Overlap eta of high shear and pre-impact chains",
                      "Minimum of eta after the impact: " + re +
                          " (paper: > 95% for u = 1, > 72% for u = 1000; chance level 50%)."});
    }
  }

  // Fig. 7b: force-chain particles with particle I; Fig. 7c-f: stair plots.
  if (base) {
    const RecordReader rec(base->record);
    render::LayerOptions opt;
    opt.width = pw;
    opt.height = ph;
    opt.title = "(b) chains (|Tr| > median), I in red";
    FrameBuf b;
    render::LayerInputs in = frame_inputs(*base, rec, 0, b);
    in.tau = NAN;
    render::Scene scene = render::build_layers(std::vector<std::string>{"chains"}, in, opt);
    render::DrawList mark;
    mark.name = "particle I";
    render::Circle c;
    c.x = static_cast<float>(base->impact_x);
    c.y = static_cast<float>(base->impact_y);
    c.radius =
        static_cast<float>(rec.statics().radius[static_cast<std::size_t>(base->impact_particle)]);
    c.fill = Rgba{1, 0, 0, 1};
    mark.circles.push_back(c);
    scene.lists.insert(scene.lists.end() - 1, mark);
    save(r.render(scene), o, "fig7b_chains.png");
    int n_chain = 0;
    for (std::uint8_t v : base->chain) n_chain += v;
    figs.push_back({"fig7b_chains.png", "Force-chain particles (|Tr(sigma0)| above the median)",
                    std::to_string(n_chain) + " chain particles; median/max of |Tr| = " +
                        fmt("%.3f", base->structure.median_over_max) + " (paper 0.054)."});
  }
  {
    std::vector<Image> panels;
    const double dtau = 2.65e-4;
    std::string reading;
    for (std::size_t q = 0; q < magnitudes.size(); ++q) {
      const CaseResult* c = magnitudes[q];
      if (!c) continue;
      render::PlotSpec p;
      p.title = std::string("chain-particle speed, ") + mag_labels[q];
      p.x.label = "distance from impact (l0)";
      p.y.label = "u / u_impact";
      p.y.log = true;
      p.y.lo = 1e-4;
      p.y.hi = 2;
      // Moments of equal propagation distance: tau ~ u^-0.2 (1D chains).
      const double shift = std::pow(c->plan.impact.u_impact, -0.2);
      int front = 0;
      for (int j = 1; j <= 5; ++j) {
        const double tau = j * 4 * dtau * shift;
        const int k = nearest_frame(*c, tau);
        const FrameMetrics& m = c->metrics[static_cast<std::size_t>(k)];
        render::Series s;
        s.style = render::SeriesStyle::Stairs;
        s.label = "tau " + fmt("%.2e", m.tau);
        s.color = render::series_color(j - 1);
        for (std::size_t e = 0; e <= m.chain_speed_mean.size(); ++e) s.x.push_back(double(e));
        s.y = m.chain_speed_mean;
        if (s.y.empty()) continue;
        p.series.push_back(s);
        if (j == 5) {
          for (std::size_t e = 0; e < m.chain_speed_max.size(); ++e) {
            if (m.chain_speed_max[e] * c->plan.impact.u_impact > c->u_threshold) front = int(e) + 1;
          }
        }
      }
      if (p.series.empty()) continue;
      panels.push_back(draw_plot(r, p, o));
      reading += std::string(reading.empty() ? "" : ", ") + mag_labels[q] + ": " +
                 std::to_string(front) + " l0";
    }
    if (!panels.empty()) {
      save(render::tile_images(panels, 2, 6, kWhiteBg), o, "fig7cf_chain_speed_stairs.png");
      figs.push_back({"fig7cf_chain_speed_stairs.png",
                      "Speed of chain particles against distance (stair plots)",
                      "Mean u/u_impact of chain particles per 1 l0 bin at tau_j = 4 j Dtau "
                      "u^-0.2 (log y: a straight fall is exponential); reach of the last moment "
                      "(chain particles above u_th) " +
                          reading + "."});
    }
  }

  // |Tr(sigma0)| distribution with its exponential tail.
  if (base) {
    const StructureReport& s = base->structure;
    std::vector<double> v;
    for (double t : s.trace) {
      if (std::isfinite(t)) v.push_back(std::fabs(t));
    }
    render::PlotSpec p;
    p.title = "|Tr(sigma0)| distribution";
    p.x.label = "|Tr(sigma0)|";
    p.y.label = "probability density";
    p.y.log = true;
    render::Series h = render::histogram(v, 30, 0, s.max_abs_trace, false, true, "simulation");
    p.series.push_back(h);
    render::Series fit;
    fit.label = "exponential tail fit";
    fit.color = render::series_color(3);
    fit.dashed = true;
    for (int k = 0; k <= 40; ++k) {
      const double x = s.tail.x0 + (s.max_abs_trace - s.tail.x0) * k / 40.0;
      fit.x.push_back(x);
      // Above the median x0 the density is 0.5 exp(-(x - x0)/scale) / scale.
      fit.y.push_back(0.5 * std::exp(-(x - s.tail.x0) / s.tail.scale) / s.tail.scale);
    }
    p.series.push_back(fit);
    save(draw_plot(r, p, o), o, "fig_trace_distribution.png");
    figs.push_back({"fig_trace_distribution.png", "Distribution of |Tr(sigma0)|",
                    "Exponential tail above the median (scale " + fmt("%.3g", s.tail.scale) +
                        ", KS distance " + fmt("%.3f", s.tail.ks) +
                        "); P(|Tr| > 100) = " + fmt("%.4f", s.p_trace_above) + " (paper 0.0073)."});
  }

  // Fig. 9 and 10: boulder and power-law cases, speed and shear panels.
  const struct {
    const char* key;
    const char* file;
    const char* title;
    double t1, t2;
  } composites[] = {
      {"boulder_u021", "fig9_boulder.png", "Boulder impact (40 m), u = 0.21", 1.37e-3, 4.38e-3},
      {"powerlaw_u464", "fig10_powerlaw.png", "Power-law aggregate, u = 4.64", 8.0e-4, 2.67e-3}};
  for (const auto& cs : composites) {
    const CaseResult* c = find(cases, cs.key);
    if (!c) continue;
    const RecordReader rec(c->record);
    render::LayerOptions opt;
    opt.width = pw;
    opt.height = ph;
    opt.camera = aggregate_camera(*c, rec, pw, ph);
    opt.speed_threshold = 0.0025;
    const int k1 = nearest_frame(*c, cs.t1), k2 = nearest_frame(*c, cs.t2);
    std::vector<Image> panels{
        draw_frame(r, *c, rec, 0, {"stress0", "impact"}, opt, "(a) Tr(sigma0)"),
        draw_frame(r, *c, rec, k1, {"stress0", "speed", "impact"}, opt, "(b) speed"),
        draw_frame(r, *c, rec, k2, {"stress0", "speed", "impact"}, opt, "(c) speed"),
        draw_frame(r, *c, rec, k2, {"stress0", "shear12"}, opt, "(d) |sigma12|")};
    save(tile(panels, 2), o, cs.file);
    const FrameMetrics& m = c->metrics[static_cast<std::size_t>(k2)];
    figs.push_back({cs.file, cs.title,
                    std::string(c->note.empty() ? "" : "(" + c->note + ") ") + "At tau " +
                        fmt("%.3g", m.tau) + ": D = " + fmt("%.3f", m.D) + ", movers " +
                        chain_share(m) + ", eta = " + fmt("%.2f", m.eta) + "."});
  }

  // 1D chains: travel time of the velocity peak against u_impact.
  if (!chain.runs.empty()) {
    render::PlotSpec p;
    p.title =
        "1D chain: peak travel time over " + std::to_string(chain.to - chain.from) + " spheres";
    p.x.label = "u_impact";
    p.y.label = "travel time (t0)";
    p.x.log = true;
    p.y.log = true;
    std::string reading;
    for (std::size_t e = 0; e < chain.embeddings.size(); ++e) {
      render::Series s;
      s.style = render::SeriesStyle::Line;
      s.color = render::series_color(static_cast<int>(e));
      s.label = "embedding " + fmt("%.0e", chain.embeddings[e]) + " d: slope " +
                fmt("%.3f", chain.exponents[e]);
      for (const ChainRun& run : chain.runs) {
        if (run.embedding == chain.embeddings[e] && run.travel_tau > 0) {
          s.x.push_back(run.u_impact);
          s.y.push_back(run.travel_tau);
        }
      }
      render::Series pts = s;
      pts.style = render::SeriesStyle::Points;
      pts.label.clear();
      pts.width = 8;
      p.series.push_back(s);
      p.series.push_back(pts);
      reading += std::string(reading.empty() ? "" : ", ") + fmt("%.0e d", chain.embeddings[e]) +
                 ": " + fmt("%.3f", chain.exponents[e]);
    }
    save(draw_plot(r, p, o), o, "fig_chain1d.png");
    figs.push_back({"fig_chain1d.png", "1D sphere chain: propagation time against u_impact",
                    "Fitted exponents of travel time vs u_impact per embedding: " + reading +
                        " (paper -0.2); larger embedding travels faster."});
  }
  return figs;
}

}  // namespace rubble::cli::reproduce
