// figures.cpp — the paper's figures from the reproduction's records
// and metrics: layered maps (tiled into panels), plots and the movie. Each
// figure comes with a one-line reading computed from the same data.
#include <cmath>
#include <string>
#include <vector>

#include "draw.hpp"
#include "rubble/render/renderer.hpp"
#include "rubble/reproduce/reproduce.hpp"

namespace rubble::reproduce {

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
  using namespace figures;  // NOLINT: the figures' own pieces
  render::Renderer r(o.width, o.height);
  FigureSet s(r, o, cases, chain);
  s.pw = o.width * 5 / 8;
  s.ph = o.height * 5 / 8;
  s.u1 = find_ran(cases, "bidisp_u1");
  s.u10 = find_ran(cases, "bidisp_u10");
  s.u100 = find_ran(cases, "bidisp_u100");
  s.u1000 = find_ran(cases, "bidisp_u1000");
  s.ib = find_ran(cases, "interior_b");
  s.ic = find_ran(cases, "interior_c");
  s.id = find_ran(cases, "interior_d");
  s.magnitudes = {s.u1, s.u10, s.u100, s.u1000};
  s.mag_labels = {"u = 1", "u = 10", "u = 100", "u = 1000"};

  // Fig. 2a and the |Tr| distribution come from the aggregate of case a.
  s.base = s.u10 ? s.u10 : s.u1;
  if (s.base) s.figs.push_back(fig_pre_impact(r, *s.base, {s.ib, s.ic, s.id}, o));
  // The figures in the paper's order (REPORT.md lists them so).
  fig_speed_u10(s);
  fig_interior(s);
  fig_sectors(s);
  fig_d_u1(s);
  fig_uw_eta(s);
  fig_chains(s);
  fig_stairs(s);
  fig_trace_distribution(s);
  fig_composites(s);
  fig_chain1d(s);
  return std::move(s.figs);
}

}  // namespace rubble::reproduce
