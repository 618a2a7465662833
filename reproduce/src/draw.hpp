// draw.hpp — the pieces of the reproduction's figures (see
// figures.cpp): drawing helpers shared by the layered maps
// (maps.cpp) and the plots (plots.cpp), and one function
// per figure, each appending its Figure with a one-line reading.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "rubble/record.hpp"
#include "rubble/render/image.hpp"
#include "rubble/render/layers.hpp"
#include "rubble/render/plot.hpp"
#include "rubble/render/renderer.hpp"
#include "rubble/reproduce/reproduce.hpp"

namespace rubble::reproduce::figures {

inline constexpr render::Rgba kYellow{1.0f, 0.85f, 0.1f, 1};
inline constexpr render::Rgba kWhiteBg{1, 1, 1, 1};

// printf-style formatting of one number.
std::string fmt(const char* f, double a);

// One recorded frame with the layer inputs derived from it.
struct FrameBuf {
  RecordFrame f;
  std::vector<double> stress_nd;
  std::vector<render::ContactPair> pairs;
};
// The layer inputs of frame k of a case (pointing into b).
render::LayerInputs frame_inputs(const CaseResult& c, const RecordReader& rec, int k, FrameBuf& b);
// Draws the named layers of frame k of a case.
render::Image draw_frame(render::Renderer& r, const CaseResult& c, const RecordReader& rec, int k,
                         const std::vector<std::string>& layers, render::LayerOptions opt,
                         const std::string& title);
// A camera fitted to the pre-impact aggregate (shared by a case's frames so
// panels line up).
render::Camera aggregate_camera(const CaseResult& c, const RecordReader& rec, int w, int h);
void save(const render::Image& img, const FigureOptions& o, const std::string& file);
render::Image tile(const std::vector<render::Image>& panels, int cols);
render::Image draw_plot(render::Renderer& r, render::PlotSpec spec, const FigureOptions& o);
// "S% on chains (chance C%)": the share of the movers (impacted one
// excluded) that are force-chain particles and the share chance gives at
// the same distances from the impact (FrameMetrics).
std::string chain_share(const FrameMetrics& m);

// What every figure draws from: the renderer, the options, the cases (by
// role) and the figures so far.
struct FigureSet {
  FigureSet(render::Renderer& renderer, const FigureOptions& options,
            const std::vector<CaseResult>& all, const ChainStudy& chain_study)
      : r(renderer), o(options), cases(all), chain(chain_study) {}
  render::Renderer& r;
  const FigureOptions& o;
  const std::vector<CaseResult>& cases;
  const ChainStudy& chain;
  int pw = 0, ph = 0;  // tiled panels
  const CaseResult *u1 = nullptr, *u10 = nullptr, *u100 = nullptr, *u1000 = nullptr;
  const CaseResult *ib = nullptr, *ic = nullptr, *id = nullptr;
  const CaseResult* base = nullptr;  // case a's aggregate: Fig. 2a, chains, |Tr|
  std::vector<const CaseResult*> magnitudes;
  std::array<const char*, 4> mag_labels{};
  std::vector<Figure> figs;
};

// Layered maps (maps.cpp).
// The pre-impact map (paper Fig. 2a): Tr(sigma0), particles I and II ringed,
// impact arrows a (on I) and b, c, d (on II).
Figure fig_pre_impact(render::Renderer& r, const CaseResult& a,
                      const std::vector<const CaseResult*>& interior, const FigureOptions& o);
// Fig. 2b-d: speed over Tr(sigma0) for u = 10, and the movie.
void fig_speed_u10(FigureSet& set);
// Fig. 5: interior impacts b, c, d at tau = 6.63e-4, zoomed on particle II.
void fig_interior(FigureSet& set);
// Fig. 7b: force-chain particles with particle I.
void fig_chains(FigureSet& set);
// Fig. 9 and 10: boulder and power-law cases, speed and shear panels.
void fig_composites(FigureSet& set);

// Plots (plots.cpp).
// Fig. 6a: D per sector for case c.
void fig_sectors(FigureSet& set);
// Fig. 6b: D(tau) for cases a-d at u = 1.
void fig_d_u1(FigureSet& set);
// Fig. 7a: u_w(tau) and Fig. 8: eta(tau) for the four magnitudes.
void fig_uw_eta(FigureSet& set);

void fig_stairs(FigureSet& set);
// |Tr(sigma0)| distribution with its exponential tail.
void fig_trace_distribution(FigureSet& set);
// 1D chains: travel time of the velocity peak against u_impact.
void fig_chain1d(FigureSet& set);

}  // namespace rubble::reproduce::figures
