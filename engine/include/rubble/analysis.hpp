// rubble/analysis.hpp — the science of a configuration: quadron areas,
// particle-scale stress, force chains and the propagation metrics of an
// impact (Huang et al., "Force chains bias the dynamic response to impacts in
// rubble-pile asteroids", Sec. 2.1-2.2 and 3.2-3.3).
//
// Inputs are plain spans (structure of arrays, each of length N) and the
// contact list of rubble/contact.hpp; nothing here needs a World. Every
// function is deterministic: the same inputs give the same bits (fixed
// summation orders, sorts with total orders, no hashing).
//
// Contact network (Ball & Blumenfeld 2002; Blumenfeld 2004; paper Sec. 2.1):
//   - nodes are contact points c = x_i + (r_i - overlap/2) n;
//   - around each particle its contact points are joined anticlockwise by
//     edges r_q (edge k of particle p runs from p's k-th to (k+1)-th contact);
//   - cells are the faces of this planar graph. A face is traversed by the
//     rule "the edge of p that ends at the contact with q is followed by the
//     edge of q that starts at that contact"; this is a permutation of the
//     directed edges, so every edge lies on exactly one face. Voids come out
//     clockwise (negative signed area), as in the paper's Fig. 1;
//   - particle centroid = mean of its network contact points, cell centroid
//     = mean of the cell's nodes (counted once per visit);
//   - the quadron of edge r_q (particle p, cell c) has the diagonals r_q and
//     R_q = (cell centroid) - (particle centroid). Its area is the signed
//     area of the quadrilateral (P, a, C, b):
//         A_q = 1/2 (R_q x r_q) = 1/2 (R_x r_y - R_y r_x).
//     The paper writes 1/2 (C_q - C_q^T) = A_q [[0, 1], [-1, 0]] with
//     C_q = r_q (x) R_q, i.e. A_q = 1/2 (r_x R_y - r_y R_x); with its edges
//     anticlockwise around particles that is minus the area, so the sign here
//     is flipped to make convex quadrons positive. The factor 1/2 is exact:
//     a quadrilateral's area is half the cross product of its diagonals.
//
// Stated rules:
//   - Rattlers: particles with fewer than 2 contacts are removed from the
//     network together with their contacts, repeatedly, until every remaining
//     particle has >= 2 network contacts (the 2-core of the contact graph).
//     Rattlers own no quadron: area 0, stress NaN (undefined); statistics skip
//     NaN. Their contact forces still act on their network neighbours' stress.
//   - Outer boundary: in each connected component of the network the face
//     with the largest positive signed area is the outer boundary, not a cell.
//     An edge on it gets a closing quadron whose cell point is the midpoint of
//     the edge, i.e. the triangle (particle centroid, a, b). Then the sum of
//     all A_q equals exactly (to rounding) the area enclosed by the boundary
//     polygon through the outer contact points.
//   - Overlapping quadrons: A_q = area(P, a, b) + area(a, C, b), the slice
//     of the particle's contact polygon fanned from its centroid plus the
//     slice of the cell fanned from the cell centroid. A quadron overlaps its
//     neighbours when a slice is inverted (the cell centroid not strictly on
//     the cell side of r_q: star-like or tortuous cells). It keeps its signed
//     area, so the tessellation stays exact (sum A_q = boundary area); the
//     fraction of sum |A_q| in such quadrons is reported (paper: < 0.22%).
//     Non-convex quadrons (diagonals not crossing) that do not overlap are
//     counted separately: they tile the cell without overlap.
//   - Particle area (the stress denominator): A_p = sum over p's quadrons of
//     |A_q|. A quadron's sign says only whether the region it spans also
//     lies in a neighbour's quadron (Blumenfeld's reply to Ciamarra, 2007:
//     negative quadrons make the signed sum exact); the region belongs to p
//     either way. So p's quadrons never cancel: on the shipped bidisperse_3000
//     a 2-contact particle with quadrons +12.67 and -12.61 m^2 has A_p =
//     25.3 m^2 (its disk: 19.6 m^2), not 0.056 m^2 (|Tr| 1870 -> 4.1), and
//     no network particle gets A_p <= 0 from cancellation. Over all
//     particles sum A_p = sum |A_q| exceeds the system area by twice the
//     negative quadrons' area (2.6-3.9% on the shipped N ~ 3000 aggregates):
//     the paper's "simply handling the overlapping quadron areas". The
//     signed sum is kept per particle (signed_area) and in total_area.
//     docs/stress.md compares this rule with the alternatives (a floor at a
//     fraction of the disk, unsigned fan slices).
//   - A quadron whose |A_q| is below 1e-12 |r_q|^2 (its cell point on its
//     edge's line, up to rounding; exactly 0 for the outer closing triangle
//     of a 2-contact particle) adds 0. A network particle whose every quadron is so
//     degenerate has A_p = 0 and undefined stress (NaN): a 2-contact particle
//     with both edges on the outer boundary (a bridge of single particles
//     between two parts of a component), or one whose cells' centroids all
//     lie on its edge's line. nonpositive_area counts them (0 on every
//     shipped aggregate; nonpositive_signed_area, the signed rule's count,
//     was 44-57 on each N ~ 3000 one).
//   - Components nested inside another component's void are not detected;
//     their area is then counted twice (never seen in formed aggregates).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "rubble/contact.hpp"
#include "rubble/units.hpp"

namespace rubble {

// ---------------------------------------------------------------- quadrons

// One quadron: edge r_q of particle p from node a to node b (anticlockwise
// around p), bounded by cell c.
struct Quadron {
  std::int32_t particle = 0;                  // p
  std::int32_t cell = 0;                      // index into QuadronTessellation::cells
  std::int32_t contact_a = 0, contact_b = 0;  // contact indices of nodes a, b
  double ax = 0, ay = 0, bx = 0, by = 0;      // node positions (m)
  double area = 0;                            // signed A_q (m^2)
  bool overlapping = false;                   // a fan slice is inverted: overlaps its neighbours
  bool convex = true;                         // diagonals r_q and R_q cross
  bool outer = false;  // closed by the boundary polygon (cell is an outer face)
};

// A face of the contact network: a void cell or an outer boundary.
struct Cell {
  std::int32_t first = 0, count = 0;  // its edges: QuadronTessellation::face_edges[first, +count)
  std::int32_t component = 0;         // connected component of the network
  double cx = 0, cy = 0;              // centroid, mean of the nodes (m)
  double signed_area = 0;             // shoelace area of the node polygon (m^2), < 0 for voids
  bool outer = false;                 // outer boundary of its component
};

struct QuadronTessellation {
  // Per particle (N).
  std::vector<double> area;                    // A_p = sum of its |A_q| (m^2), 0 for rattlers
  std::vector<double> signed_area;             // sum of its signed A_q (m^2), 0 for rattlers
  std::vector<double> centroid_x, centroid_y;  // mean network contact point (m), NaN for rattlers
  std::vector<std::int32_t> coordination;      // number of contacts (all of them)
  std::vector<std::uint8_t> rattler;           // 1: not in the network
  std::vector<std::uint8_t> boundary;          // 1: has an edge on an outer boundary
  // Per contact (contacts.size()): 1 if both particles are in the network.
  std::vector<std::uint8_t> network_contact;
  // Quadrons grouped by particle (ascending), anticlockwise within a particle.
  std::vector<Quadron> quadrons;
  std::vector<std::int32_t> particle_first;  // (N + 1) quadrons of p: [first[p], first[p+1])
  // Faces; face_edges holds quadron indices in traversal order (clockwise
  // around voids, anticlockwise along outer boundaries).
  std::vector<Cell> cells;
  std::vector<std::int32_t> face_edges;
  int components = 0;
  // Totals.
  double total_area = 0;      // sum of all A_q (m^2)
  double boundary_area = 0;   // area enclosed by the outer boundary polygons (m^2)
  double abs_area = 0;        // sum |A_q| (m^2)
  double particle_area = 0;   // sum of the particles' A_p (m^2): abs_area less degenerate quadrons
  double overlap_area = 0;    // sum |A_q| over overlapping quadrons (m^2)
  double nonconvex_area = 0;  // sum |A_q| over non-convex quadrons (m^2), overlapping included
  int void_cells = 0;         // faces that are not outer boundaries
  int inverted_cells = 0;     // non-outer faces with positive signed area (non-planar input)
  int nonpositive_area = 0;   // network particles with area <= 0 (stress NaN)
  int nonpositive_signed_area = 0;  // network particles with signed_area <= 0 (for comparison)

  // |total_area - boundary_area| / boundary_area (0 for an empty network).
  double tessellation_rel_error() const;
  // particle_area / boundary_area - 1: what the particle-area rule adds to
  // the system area (0 for an empty network).
  double particle_area_excess() const;
  // overlap_area / abs_area and nonconvex_area / abs_area (0 for an empty network).
  double overlap_fraction() const;
  double nonconvex_fraction() const;
};

// Builds the contact network, its cells and quadrons into `out` (its vectors
// are reused; a few temporaries are allocated per call). Throws rubble::Error for
// a contact with i >= j, an index out of range, a non-finite value, or a pair
// listed twice.
void compute_quadrons(std::span<const double> x, std::span<const double> y,
                      std::span<const double> radius, std::span<const Contact> contacts,
                      QuadronTessellation& out);

// ------------------------------------------------------------------ stress

// Per-particle inputs of the stress tensor (each of length N).
struct StressInput {
  std::span<const double> radius;   // m
  std::span<const double> inertia;  // J (kg m^2)
  std::span<const double> omega;    // angular velocity (rad/s)
  std::span<const double> torque;   // total torque J domega/dt (N m)
  std::span<const Contact> contacts;
};

// The bracket of the paper's eq. 3 (N x 4, row-major xx, xy, yx, yy; N m):
//   M_p = sum_j f (x) r + [[J w^2, J dw/dt], [-J dw/dt, J w^2]],
// M_ab = sum_j f_a r_b, f = force of j on p, r = p's centre to the contact
// point. Contacts are summed in their list order.
void stress_moment(const StressInput& in, std::span<double> out_moment);

// sigma_p = M_p / A_p (N x 4, same layout as the record's stress field, N/m
// in SI); NaN where A_p <= 0 (rattlers, degenerate areas). `scale`
// multiplies the result: 1 for SI, 1/sigma0 for the nondimensional stress.
void particle_stress(const StressInput& in, std::span<const double> area, double scale,
                     std::span<double> out_stress);

// 1/sigma0 of the nondimensional units (sigma~ = sigma/sigma0).
double nondimensional_stress_scale(const Units& units);

// --------------------------------------------------------------- structure

// Value of the q-quantile (0 <= q <= 1) of the finite entries of `values`,
// linear interpolation between order statistics (position q*(n-1)); NaN if
// there is none. Sorts a copy into `scratch`.
double quantile(std::span<const double> values, double q, std::vector<double>& scratch);

// Flags values > quantile(values, 1 - fraction): the top `fraction` of the
// finite entries (ties at the threshold are excluded). NaN entries get 0.
void top_fraction(std::span<const double> values, double fraction,
                  std::span<std::uint8_t> out_flags, std::vector<double>& scratch);

struct StructureOptions {
  double chain_fraction = 0.5;   // force chains: top fraction of |Tr| (0.5: above the median)
  double trace_threshold = 100;  // P(|Tr(sigma~0)| > threshold)
  int histogram_bins = 40;       // bins of the |Tr| distribution over [0, max]
};

// Exponential-tail fit of the |Tr| distribution: for x > x0 (the median),
// P(X > x | X > x0) = exp(-(x - x0)/scale); maximum-likelihood scale = mean
// of (x - x0) over the tail; ks = Kolmogorov-Smirnov distance of the tail's
// empirical survival function from the fit (0 = perfect).
struct TailFit {
  double x0 = 0, scale = 0, ks = 0;
  int samples = 0;
};

// Fits the tail of `values` above x0 (finite entries only), see TailFit.
TailFit fit_exponential_tail(std::span<const double> values, double x0);

struct StructureInput {
  std::span<const double> x, y, radius, mass, inertia, omega, torque;  // (N), SI
  std::span<const Contact> contacts;
  Units units{};
};

struct StructureReport {
  QuadronTessellation tessellation;
  std::vector<double> stress;       // (N x 4) nondimensional sigma~0, NaN where undefined
  std::vector<double> trace;        // (N) Tr(sigma~0), NaN where undefined (< 0: compression)
  std::vector<std::uint8_t> chain;  // (N) 1: force-chain particle
  // |Tr| distribution: histogram over [0, max|Tr|] (probability density).
  std::vector<double> histogram_edges;    // (bins + 1)
  std::vector<double> histogram_density;  // (bins)
  TailFit tail;
  double median_abs_trace = 0, max_abs_trace = 0, median_over_max = 0;
  double p_trace_above = 0;    // fraction of defined particles with |Tr| > trace_threshold
  int stressed_particles = 0;  // particles with a defined stress
  int rattlers = 0;
  double coordination_all = 0;          // 2 * contacts / N
  double coordination_no_rattlers = 0;  // 2 * network contacts / network particles
  // Bulk coordination (the paper's "bulk mean coordination numbers"): the
  // mean number of network contacts of the network particles that have no
  // edge on an outer boundary (tessellation.boundary == 0). The boundary
  // layer's particles rest on the free surface with 2 network contacts
  // each by construction, which pulls the all-network mean down.
  double coordination_bulk = 0;
  int bulk_particles = 0;
  // Filling fraction: disk area inside the boundary polygon over its area.
  // Network particles count pi r^2 minus the circular segments their outer
  // edges cut off; rattlers count pi r^2 when their centre is inside.
  double filling_fraction = 0;
  // Filling fraction by a second rule: all disk area over the area of the
  // convex hull of the disks, which also counts the boundary layer's voids
  // and the hollows of the outline. The paper (Sec. 3.1, 0.75-0.79) does
  // not state its rule, so both are reported.
  double filling_fraction_hull = 0;
  double com_x = 0, com_y = 0;    // centre of mass (m)
  double radius_of_gyration = 0;  // R_g = sqrt(sum m r^2 / sum m) about the COM (m)
};

StructureReport analyze_structure(const StructureInput& in, const StructureOptions& options);

// ------------------------------------------------------------- propagation

struct PropagationOptions {
  double alpha = 0.01;         // u_th = alpha * u_impact
  double u_threshold = 0;      // > 0: absolute u_th (nondimensional), overrides alpha
  double window_t0 = 1.33e-4;  // T of u_w (t0 units; the paper's 50 steps of 2.66e-6 t0)
  double s1_fraction = 0.5;    // S1: top fraction of pre-impact |Tr|
  double s2_fraction = 0.3;    // S2: top fraction of dynamic shear max(|s12|, |s21|)
  double bin_width = 1.0;      // chain-speed distance bins (units of l0)
};

// Failure flags already set before the impact, per contact pair. A static
// packing rests with many contacts at their Coulomb or rolling cap (the
// shipped N = 3000 aggregate: ~90 sliding, ~540 rolling); those are not
// failure events of the response, so new_flags() keeps only the bits that
// were not set on the same pair (i, j) before the impact.
class PreImpactFlags {
 public:
  PreImpactFlags() = default;
  explicit PreImpactFlags(std::span<const Contact> pre_impact);
  std::uint32_t new_flags(const Contact& c) const;

 private:
  std::vector<std::uint64_t> keys_;  // (i << 32 | j), sorted
  std::vector<std::uint32_t> flags_;
};

// The pre-impact configuration and the impact.
struct PropagationSetup {
  std::span<const double> x, y, mass, radius;      // (N) pre-impact, SI
  std::span<const double> pre_trace;               // (N) Tr(sigma~0), NaN where undefined
  std::span<const std::int32_t> pre_coordination;  // (N) pre-impact contacts, or empty
  std::span<const Contact> pre_contacts;  // pre-impact contacts: their flags are not failures
  Units units{};
  double dt = 0;           // step (s)
  double impact_time = 0;  // run time of the impulse (s): tau = (t - impact_time)/t0
  int impact_particle = 0;
  double impact_dir_x = 1, impact_dir_y = 0;  // direction of the velocity impulse
  double u_impact = 1;                        // |impulse| / v0
};

// The pre-impact state a propagation analysis starts from (the frame just
// before the impulse): its positions, masses, radii and contacts, copied so
// that a PropagationSetup can point into them, and its structure, whose
// stress Tr(sigma~0) defines the force chains S1.
struct PreImpact {
  std::vector<double> x, y, mass, radius;  // (N) SI
  std::vector<Contact> contacts;
  Units units{};
  StructureReport structure;
};

// The pre-impact stress helper: analyze_structure() of `in`, kept with the
// arrays above. Every propagation analysis (records, benchmarks) uses it.
PreImpact pre_impact(const StructureInput& in, const StructureOptions& options);

// The setup of a propagation analysis from its pre-impact state (whose
// arrays it points into: `pre` must outlive it) and the impulse: particle,
// unit direction (x, y), u_impact = |impulse| / v0, applied at run time
// impact_time (s), with steps of dt (s).
PropagationSetup propagation_setup(const PreImpact& pre, double dt, int impact_particle,
                                   const double impact_direction[2], double u_impact,
                                   double impact_time);

// One frame after the impact.
struct PropagationFrame {
  std::int64_t step = 0;                 // steps since the start of the run
  double time = 0;                       // s
  std::span<const double> x, y, vx, vy;  // (N) SI
  std::span<const Contact> contacts;     // empty: no failures / scattered counts
  bool has_contacts = false;
  std::span<const double> stress;  // (N x 4) sigma~, empty: eta is NaN
};

struct FailureEvent {
  std::int32_t i = 0, j = 0;
  double x = 0, y = 0;      // contact point (m)
  std::uint32_t flags = 0;  // kSliding | kRolling (rubble/contact.hpp)
  bool chain_pair = false;  // exactly one of i, j is a force-chain particle
};

struct FrameMetrics {
  std::int64_t step = 0;
  double tau = 0;  // t / t0
  double D = 0;    // mean propagating distance / R_g (0 if none moves)
  int moving = 0;  // particles with u > u_th
  // Do the movers ride the chains? Among the movers other than the impacted
  // particle (moving_response of them), moving_chain are force-chain
  // particles (S1); moving_chain_chance is the number expected if the chain
  // labels were shuffled among particles at the same pre-impact distance
  // from the impact point (bins of bin_width l0): the chance level for the
  // same region. moving_chain > moving_chain_chance: the response prefers
  // the chains beyond what their density where it arrived explains.
  int moving_response = 0;
  int moving_chain = 0;
  double moving_chain_chance = 0;
  // The same for the responders: every particle (the impacted one excluded)
  // that has been faster than u_th in this or an earlier frame. A chain
  // particle that responded first and has come to rest is still one, so
  // late frames measure who the response reached, not who is still moving.
  int responded_response = 0;
  int responded_chain = 0;
  double responded_chain_chance = 0;
  // How far the response has reached: the 95th percentile of the pre-impact
  // distances from the impact point of the particles reached so far, over
  // the largest pre-impact distance of any particle (the aggregate's extent
  // seen from the impact point); 0 while none is reached.
  double reach = 0;
  std::array<double, 8> D_sector{};  // D per sector (see PropagationAnalyzer)
  std::array<int, 8> moving_sector{};
  double u_w = 0;  // (D(tau) - D(tau - T)) / T, NaN before tau0 + T
  double eta = 0;  // N(S1 n S2) / N(S2), NaN without stress
  // eta with S1 ranked over all N particles (those without a stress at the
  // bottom) instead of over the particles with a stress: the paper does not
  // say which it ranks. NaN without stress.
  double eta_all_n = 0;
  // N(S2): how many particles eta rests on. Late in a disruptive impact few
  // particles keep a stress, and eta becomes the share of a handful.
  int eta_count = 0;
  // Of S2, the particles the response has reached (responded_*, this frame
  // or earlier), and how many of those are in S1: eta's minimum in a violent
  // impact is set by the other part, stressed but not (yet) faster than u_th.
  int eta_reached_count = 0, eta_reached_s1 = 0;
  // Contact measures; -1 when the frame carries no contacts. Failures are
  // flags set now but not on the same pair before the impact (with
  // PropagationSetup::pre_contacts; without it, every flag set now).
  int sliding = 0, rolling = 0;  // contacts that failed since the impact
  int failures_chain_pair = 0;   // failing contacts between a chain and a non-chain particle
  std::vector<FailureEvent> failures;
  int zero_coordination = 0;            // particles without contacts
  std::vector<std::int32_t> scattered;  // coordination 0 now, > 0 before the impact
  // Speed of force-chain particles vs distance from the impact point:
  // bin k covers [k, k+1) * bin_width * l0; mean and max of u / u_impact.
  std::vector<double> chain_speed_mean, chain_speed_max;
  std::vector<std::int32_t> chain_speed_count;
};

// Dynamic measures of the paper's Sec. 3.2-3.3 over a sequence of frames.
//   - Distances are measured from the impact point r_impact, the impacted
//     particle's pre-impact position, and normalised by the pre-impact R_g:
//       D = sum_i H(u_i - u_th) |r_i - r_impact| / (R_g sum_i H(u_i - u_th)),
//     H(x) = 1 for x > 0 (strictly faster than u_th); D = 0 while none is.
//   - Sectors: the plane around r_impact is cut into 8 sectors of 45 degrees;
//     sector 1 (index 0) spans [0, 45) degrees measured anticlockwise from the
//     impact direction, sector k spans [45(k-1), 45k). A particle at r_impact
//     belongs to sector 1. D_sector[k] uses only the particles of sector k.
//   - u_w(tau) = (D(tau) - D(tau - T)) / T, T = window_t0 rounded to a whole
//     number of steps (at least one);
//     D(tau - T) is interpolated linearly between the bracketing frames.
//   - eta = N(S1 n S2) / N(S2), S1 = top s1_fraction of pre-impact |Tr|,
//     S2 = top s2_fraction of the dynamic shear max(|s12|, |s21|) of this
//     frame; both over particles with a defined stress in their frame.
//   - Force chains for the chain speeds and failure pairs are S1.
class PropagationAnalyzer {
 public:
  // Throws rubble::Error for a bad impact particle, a zero impact direction,
  // u_impact <= 0, dt <= 0 or spans of different lengths.
  PropagationAnalyzer(const PropagationSetup& setup, const PropagationOptions& options);

  // Frames must come in increasing step order (throws otherwise).
  const FrameMetrics& add_frame(const PropagationFrame& frame);

  const std::vector<FrameMetrics>& frames() const { return frames_; }
  const std::vector<std::uint8_t>& chain() const { return s1_; }
  double radius_of_gyration() const { return rg_; }
  double u_threshold() const { return u_th_; }
  double impact_x() const { return impact_x_; }
  double impact_y() const { return impact_y_; }
  // Sector (0..7) of the vector (dx, dy) from the impact point.
  int sector_of(double dx, double dy) const;
  // When each particle first responded: tau of the first frame it was faster
  // than u_th, +infinity if it has not yet, NaN for the impacted particle.
  const std::vector<double>& response_tau() const { return response_tau_; }
  // Do the non-chain particles respond later than the chain particles at the
  // same distance? Per pre-impact distance bin (bin_width l0, as the chance
  // level), the median response tau of its non-chain particles minus that of
  // its chain particles, over the frames added so far; particles that have
  // not responded count as responding after the last frame, so a median
  // stays defined while fewer than half of a class are missing, and a bin
  // enters only with >= 3 particles of each class and both medians defined.
  // `delay` is the mean over those bins weighted by their particle counts
  // (NaN if none), in units of t0; > 0: the chains lead.
  struct ResponseDelay {
    double delay = std::numeric_limits<double>::quiet_NaN();
    int bins = 0;              // bins that entered
    int bins_chain_first = 0;  // of them, bins where the chain median is earlier
  };
  ResponseDelay response_delay() const;
  // D's ceiling: the value D would take with every particle moving, the mean
  // pre-impact distance from the impact point over R_g. It differs between
  // impact points (a surface point sees the aggregate farther off than an
  // interior one), so D of different impact points compares over it.
  double distance_ceiling() const;

 private:
  PropagationOptions options_;
  Units units_{};
  double dt_ = 0;
  std::int64_t window_steps_ = 1;  // T in steps
  std::vector<std::uint8_t> s1_;
  std::vector<std::uint8_t> s1_all_n_;  // S1 ranked over all N (see FrameMetrics::eta_all_n)
  std::vector<double> chain_chance_;    // per particle: S1 share of its distance bin
  std::vector<double> pre_distance_;    // per particle: pre-impact distance from the impact point
  double extent_ = 0;                   // the largest of them
  // The distance bin (bin_width l0 wide) of particle p's pre-impact distance.
  std::size_t distance_bin(std::size_t p) const { return bin_of(pre_distance_[p]); }
  std::size_t distance_bin_count() const { return bin_of(extent_) + 1; }
  std::size_t bin_of(double d) const {
    return static_cast<std::size_t>(d / (options_.bin_width * units_.l0));
  }
  std::vector<double> reached_;       // scratch: distances of the particles reached so far
  std::vector<double> response_tau_;  // per particle: see response_tau()
  int impact_particle_ = 0;
  std::vector<double> radius_;
  std::vector<std::int32_t> pre_coordination_;
  PreImpactFlags pre_flags_;
  double impact_x_ = 0, impact_y_ = 0, dir_x_ = 1, dir_y_ = 0;
  double u_impact_ = 1, u_th_ = 0, rg_ = 0, impact_time_ = 0;
  std::size_t n_ = 0;
  std::vector<FrameMetrics> frames_;
  std::vector<double> shear_, scratch_;
  std::vector<std::uint8_t> s2_;
  std::vector<std::int32_t> coordination_;
};

}  // namespace rubble
