// plots.cpp — the reproduction's plots: D per sector (Fig. 6a),
// D(tau) of the interior impacts (Fig. 6b), u_w and eta (Fig. 7a, 8), the
// stair plots (Fig. 7c-f), the |Tr(sigma0)| distribution and the 1D chain's
// travel-time law.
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

namespace rubble::reproduce::figures {

namespace fs = std::filesystem;
using render::Image;
using render::Rgba;

// Fig. 6a: D per sector for case c.
void fig_sectors(FigureSet& set) {
  if (!set.ic) return;
  const CaseResult& ic = *set.ic;
  render::PlotSpec p;
  p.title = "D per sector, impact c (u = 1)";
  p.x.label = "tau";
  p.y.label = "D";
  p.legend_corner = render::PlotSpec::Corner::TopLeft;
  for (int s = 0; s < 8; ++s) {
    render::Series se;
    se.label = "sector " + std::to_string(s + 1);
    se.color = render::series_color(s);
    for (const FrameMetrics& f : ic.metrics) {
      se.x.push_back(f.tau);
      se.y.push_back(f.D_sector[static_cast<std::size_t>(s)]);
    }
    p.series.push_back(se);
  }
  // Which sector responds first: the first to pass D = 0.05.
  int first = -1;
  double t_first = 0;
  for (const FrameMetrics& f : ic.metrics) {
    for (int s = 0; s < 8 && first < 0; ++s) {
      if (f.D_sector[static_cast<std::size_t>(s)] > 0.05) {
        first = s;
        t_first = f.tau;
      }
    }
    if (first >= 0) break;
  }
  save(draw_plot(set.r, p, set.o), set.o, "fig5a_D_sectors_c.png");
  const FrameMetrics& last = ic.metrics.back();
  const auto lead = std::max_element(last.D_sector.begin(), last.D_sector.end());
  set.figs.push_back(
      {"fig5a_D_sectors_c.png", "D(tau) per sector, impact c",
       (first >= 0 ? "Sector " + std::to_string(first + 1) + " passes D = 0.05 first (tau " +
                         fmt("%.3g", t_first) + ")"
                   : std::string("No sector passes D = 0.05")) +
           "; at the end sector " + std::to_string(lead - last.D_sector.begin() + 1) +
           " leads with D = " + fmt("%.3f", *lead) + " (paper: sector 5 first, then 4)."});
}

// Fig. 6b: D(tau) for cases a-d at u = 1.
void fig_d_u1(FigureSet& set) {
  render::PlotSpec p;
  p.title = "D(tau), u = 1";
  p.x.label = "tau";
  p.y.label = "D";
  p.legend_corner = render::PlotSpec::Corner::TopLeft;
  const std::vector<std::pair<const CaseResult*, std::string>> list{
      {set.u1, "a"}, {set.ib, "b"}, {set.ic, "c"}, {set.id, "d"}};
  int k = 0;
  std::string reading;
  for (const auto& [c, name] : list) {
    ++k;
    if (!c) continue;
    render::Series se;
    se.label = name;
    se.color = render::series_color(k - 1);
    for (const FrameMetrics& f : c->metrics) {
      if (f.tau > 4.0e-3 * set.o.time_scale + 1e-12) break;
      se.x.push_back(f.tau);
      se.y.push_back(f.D);
    }
    p.series.push_back(se);
    const double ts = set.o.time_scale;
    const Efficiency e = propagation_efficiency(*c, 2e-3 * ts, 3e-3 * ts, 4e-3 * ts);
    reading += std::string(reading.empty() ? "" : "; ") + name + " " + fmt("%.1f", e.rise_slope) +
               " / " + fmt("%.3f", e.plateau);
  }
  if (!p.series.empty()) {
    save(draw_plot(set.r, p, set.o), set.o, "fig5b_D_cases.png");
    set.figs.push_back({"fig5b_D_cases.png", "D(tau) for impacts a-d",
                        "Rise slope D(2e-3)/2e-3 and plateau (mean D over tau 3e-3..4e-3): " +
                            reading + " (paper: b > c > a > d)."});
  }
}

// Fig. 7a: u_w(tau) and Fig. 8: eta(tau) for the four magnitudes.
void fig_uw_eta(FigureSet& set) {
  const std::vector<const CaseResult*>& magnitudes = set.magnitudes;
  const auto& mag_labels = set.mag_labels;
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
          fmt("%.0f%%", 100 * eta_minimum(c));
  }
  if (!pu.series.empty()) {
    save(draw_plot(set.r, pu, set.o), set.o, "fig6a_uw.png");
    set.figs.push_back(
        {"fig6a_uw.png", "Propagation speed u_w(tau)",
         "u_w falls fast after the impact and the curves converge; peak u_w " + ru + "."});
    save(draw_plot(set.r, pe, set.o), set.o, "fig8_eta.png");
    set.figs.push_back({"fig8_eta.png", "Overlap eta of high shear and pre-impact chains",
                        "Minimum of eta after the impact: " + re +
                            " (paper: > 95% for u = 1, > 72% for u = 1000; chance level 50%)."});
  }
}

void fig_stairs(FigureSet& set) {
  const std::vector<const CaseResult*>& magnitudes = set.magnitudes;
  const auto& mag_labels = set.mag_labels;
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
    panels.push_back(draw_plot(set.r, p, set.o));
    reading += std::string(reading.empty() ? "" : ", ") + mag_labels[q] + ": " +
               std::to_string(front) + " l0";
  }
  if (!panels.empty()) {
    save(render::tile_images(panels, 2, 6, kWhiteBg), set.o, "fig7cf_chain_speed_stairs.png");
    set.figs.push_back({"fig7cf_chain_speed_stairs.png",
                        "Speed of chain particles against distance (stair plots)",
                        "Mean u/u_impact of chain particles per 1 l0 bin at tau_j = 4 j Dtau "
                        "u^-0.2 (log y: a straight fall is exponential); reach of the last moment "
                        "(chain particles above u_th) " +
                            reading + "."});
  }
}

// |Tr(sigma0)| distribution with its exponential tail.
void fig_trace_distribution(FigureSet& set) {
  if (!set.base) return;
  const StructureReport& s = set.base->structure;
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
  save(draw_plot(set.r, p, set.o), set.o, "fig_trace_distribution.png");
  set.figs.push_back({"fig_trace_distribution.png", "Distribution of |Tr(sigma0)|",
                      "Exponential tail above the median (scale " + fmt("%.3g", s.tail.scale) +
                          ", KS distance " + fmt("%.3f", s.tail.ks) + "); P(|Tr| > 100) = " +
                          fmt("%.4f", s.p_trace_above) + " (paper 0.0073)."});
}

// 1D chains: travel time of the velocity peak against u_impact.
void fig_chain1d(FigureSet& set) {
  const ChainStudy& chain = set.chain;
  if (chain.runs.empty()) return;
  render::PlotSpec p;
  p.title = "1D chain: peak travel time over " + std::to_string(chain.to - chain.from) + " spheres";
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
  save(draw_plot(set.r, p, set.o), set.o, "fig_chain1d.png");
  set.figs.push_back({"fig_chain1d.png", "1D sphere chain: propagation time against u_impact",
                      "Fitted exponents of travel time vs u_impact per embedding: " + reading +
                          " (paper -0.2); larger embedding travels faster."});
}

}  // namespace rubble::reproduce::figures
