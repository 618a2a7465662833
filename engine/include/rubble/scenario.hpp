// rubble/scenario.hpp — scenario files (TOML): everything about a run in one
// readable file. Every key, unit, default and range: scenarios/README.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "rubble/world.hpp"

namespace rubble {

// Where the particles come from.
struct ParticleSpec {
  std::string aggregate;     // a formed aggregate (.h5), resolved to an absolute path; or
  std::string distribution;  // "bidisperse" | "powerlaw" (generated, then formed)
  int count = 0;             // particles to generate
  std::vector<double> diameters{5.0, 10.0};  // bidisperse (m), equal numbers
  double d_min = 5.0, d_max = 10.0;          // powerlaw range (m)
  double exponent = 3.0;                     // P(>d) ~ d^-exponent
  double total_mass = 0;         // powerlaw: generate up to this mass (kg), 0 = use count
  std::vector<double> boulders;  // surface boulders added after formation (m)
};

// Formation by gravitational collapse (paper Sec. 3.1).
struct FormationSpec {
  int nucleus = 4;                    // particles of the nucleus at the origin
  double nucleus_diameter = 0;        // (m), 0 = the largest generated diameter
  double annulus_inner = 0;           // (m), 0 = 3 nucleus diameters
  double initial_fill = 0.45;         // area fraction of the annulus filled at start
  double viscous_damping = 0;         // c (1/s), 0 = viscous_damping_t_ff / free-fall time
  double viscous_damping_t_ff = 1;    // c in 1/t_ff units (every phase's drag scales with c)
  double soft_modulus_factor = 1e-5;  // collapse at E*factor, then relax at E (1 = off)
  double steps_per_collision = 30;    // dt = Hertz time / this (at the infall speed)
  double ke_threshold = 1e-6;         // static: KE < this * |initial potential energy|
  int stable_steps = 2000;            // ... and the contact network unchanged this long
  double network_tolerance = 1e-3;  // "unchanged": <= this fraction of contacts open/close per step
  // Let rattlers land (drag 10/t_ff for >= t_r/2) and check t_r/2 without
  // drag; false: check stable_steps without drag only (see README).
  bool settle_rattlers = true;
  double max_time = 0;  // (s) safety cap, 0 = 200 free-fall times
  // Contact properties during the collapse and the stiffening (negative = the
  // [material] value); the final relaxation always uses [material]. Lower
  // friction or rolling resistance while the packing forms lets it reach a
  // denser, better-connected network (paper Sec. 3.1: "the filling fraction
  // was controlled by the particle friction properties").
  double collapse_friction = -1;
  double collapse_shape_beta = -1;
  // beta of the first relaxation at the true modulus (negative = the
  // collapse's): a packing that collapses at Table 1's beta jams loose, and
  // the first relaxation is where the stiffening's gaps close (Z is set
  // there, the filling fraction in the collapse).
  double relax_shape_beta = -1;
};

// What the impact hits, how and how hard (paper Sec. 3.1-3.3).
// Relative tolerance of ImpactSpec::mass_over_mean: the impact momentum
// M u_impact is then within 5% of the one asked for.
inline constexpr double kImpactMassTolerance = 0.05;

struct ImpactSpec {
  bool enabled = false;
  std::string target = "surface";  // "id" | "surface" | "boulder" | "interior"
  int id = -1;                     // target = "id"
  double polar_angle_deg = 0;      // target = "surface": nearest this polar angle (from +x, CCW)
  double boulder_diameter = 0;     // target = "boulder" (m)
  double point[2] = {0, 0};        // target = "interior": nearest this point (m, from the COM)
  bool on_chain = false;           // "interior": only force-chain particles (|virial| > median)
  double diameter = 0;             // "surface"/"interior": only this diameter (m), 0 = any
  // "surface"/"interior": only particles whose mass is within
  // kImpactMassTolerance of this multiple of the mean particle mass (the
  // paper's "M = 3.84 m_bar"), 0 = any; for size distributions with no
  // exact diameter to name.
  double mass_over_mean = 0;
  // "interior": only particles with at least this many contacts whose contact
  // directions leave no half-plane free (every kick direction then presses
  // on at least one neighbour); see caged_by_contacts().
  int min_contacts = 3;
  std::string direction = "center";  // "center" | "angle" | "chain"
  double angle_deg = 0;              // "angle": absolute; "chain": from the local chain, CCW
  double u_impact = 0;               // magnitude in v0 units ...
  double speed = 0;                  // ... or in m/s (exactly one of the two)
};

// How long and how finely to run.
// Defaults of a scenario run, chosen on the measured accuracy/cost Pareto
// front (README "What accuracy costs", `rubble bench accuracy`): 50 steps per
// Hertz collision and gravity refreshed every 5 steps were 12.8x faster than
// the tightest reference on the u_impact = 10 impact with a position error of
// 4e-6 d, and 6x more accurate than the paper's step (~22 steps per collision).
// A World built through the library keeps world.hpp's own defaults (k = 1).
inline constexpr double kDefaultDtHertzFraction = 0.02;
inline constexpr int kDefaultGravityEvery = 5;

struct RunSpec {
  double duration_t0 = 0;        // (t0 units) ...
  double duration_s = 0;         // ... or seconds (exactly one)
  double dt_t0 = 0;              // dt in t0 units (the paper: 2.66e-6), or
  double dt_s = 0;               // dt in seconds, or
  double dt_hertz_fraction = 0;  // dt = this * Hertz time of the lightest pair at the impact speed
                                 // (none given: kDefaultDtHertzFraction)
  int threads = 0;               // 0 = all cores
};

// Output cadence and optional fields.
struct OutputSpec {
  int every_steps = 50;            // frame cadence (steps)
  int checkpoint_every_steps = 0;  // 0 = only at the end
  // Frames (indices) whose full state the record keeps, so that
  // `rubble run --from RECORD --frame K` restarts there (hdf5-schema.md).
  std::vector<std::int64_t> checkpoint_frames;
  bool contacts = true, stress = true, coordination = true;
};

// Analysis parameters.
struct AnalysisSpec {
  double alpha = 0.01;          // u_th = alpha * u_impact (D(tau))
  double chain_fraction = 0.5;  // force chains: |Tr(sigma0)| above this quantile (median)
  double eta_s1 = 0.5;          // eta: S1 = top 50% of pre-impact |Tr|
  double eta_s2 = 0.3;          // eta: S2 = top 30% of dynamic shear
  double window_t0 = 1.33e-4;   // u_w(tau): T (t0 units; the paper: 1.33e-4)
};

// One requested rendering (a [[render]] table).
struct RenderSpec {
  std::string name;                 // output stem: <name>_NNNN.png, <name>.mp4
  std::vector<std::string> layers;  // layer names (rubble render --help)
  std::vector<double> taus;         // PNGs of the frames nearest these tau
  int png_every = 1;                // else a PNG of every png_every-th frame
  bool movie = true;                // an MP4 of every frame
  bool png = true;                  // write PNG frames
  int width = 1920, height = 1080;
  int fps = 30;
  double u_threshold = 0.01;                       // speed layer: transparent below (v0 units)
  std::vector<double> stress0_range{-100.0, 0.0};  // gray scale range of Tr(sigma0)
};

struct Scenario {
  std::string path;  // the file read
  std::string text;  // its full text (recorded in the HDF5 file)
  // --set table.key=value applied over the text (rubble/overrides.hpp),
  // in order; recorded beside the text.
  std::vector<std::string> overrides;
  std::string name;  // [scenario] name, default: file stem
  std::string description;
  std::uint64_t seed = 1;
  ParticleSpec particles;
  Material material;
  bool material_given = false;                             // the file has a [material] table
  Effects effects{.gravity_every = kDefaultGravityEvery};  // see README
  FormationSpec formation;
  ImpactSpec impact;
  RunSpec run;
  OutputSpec output;
  AnalysisSpec analysis;
  std::vector<RenderSpec> renders;
};

// Reads and validates a scenario. Throws rubble::Error "FILE:LINE: [table]
// key: reason" for malformed TOML, unknown keys, wrong types, out-of-range
// values and missing referenced files.
Scenario load_scenario(const std::string& path);
// The same from text (path is used in messages and to resolve files).
Scenario parse_scenario(const std::string& text, const std::string& path);

// The keys (dotted, "[material] friction" as "material.friction") whose
// values differ between two scenario texts, except those a resumed run may
// change: [output] every_steps and checkpoint_every_steps, [[render]],
// [analysis], [run] threads and [scenario] description. Empty: the texts
// describe the same physics.
std::vector<std::string> physics_differences(const std::string& recorded, const std::string& text);
// [output] every_steps of a scenario text (its default if absent).
std::int64_t recorded_output_every_steps(const std::string& text);
// The same with overrides "table.key=value" applied to the file's tables
// before validation (rubble/overrides.hpp); an error about an overridden key
// ends with "(from --set table.key=value)".
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides);
Scenario parse_scenario(const std::string& text, const std::string& path,
                        const std::vector<std::string>& overrides);

}  // namespace rubble
