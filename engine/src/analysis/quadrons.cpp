// quadrons.cpp — contact network, cells and quadron areas (Ball & Blumenfeld
// 2002; Blumenfeld 2004; Huang et al. Sec. 2.1). The rules are stated in
// rubble/analysis.hpp.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "analysis/analysis_util.hpp"
#include "rubble/analysis.hpp"
#include "rubble/error.hpp"

namespace rubble {

using analysis_detail::cross;
using analysis_detail::kNaN;

namespace {

// 0 for directions with angle in [0, pi), 1 for [pi, 2 pi): the first key of
// the anticlockwise order, so that sorting needs no trigonometry (libm trig
// may differ between platforms; comparisons of products do not).
inline int half_plane(double dx, double dy) {
  return (dy < 0 || (dy == 0 && dx < 0)) ? 1 : 0;
}

// One end of a network contact seen from its particle.
struct Incidence {
  std::int32_t contact;
  std::int32_t other;  // the particle at the far side of the contact
  double dx, dy;       // direction from the particle's centre to the contact
};

std::string contact_label(std::size_t c, const Contact& k) {
  return "contact " + std::to_string(c) + " (i=" + std::to_string(k.i) +
         ", j=" + std::to_string(k.j) + ")";
}

// Checks the contract of rubble/contact.hpp for every contact.
void validate(std::size_t n, std::span<const double> x, std::span<const double> y,
              std::span<const double> radius, std::span<const Contact> contacts) {
  if (y.size() != n || radius.size() != n) {
    throw Error("compute_quadrons: x, y and radius must have the same length (" +
                std::to_string(n) + ", " + std::to_string(y.size()) + ", " +
                std::to_string(radius.size()) + ")");
  }
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    const Contact& k = contacts[c];
    if (k.i < 0 || k.j < 0 || static_cast<std::size_t>(k.j) >= n ||
        static_cast<std::size_t>(k.i) >= n) {
      throw Error("compute_quadrons: " + contact_label(c, k) +
                  ": particle index out of range [0, " + std::to_string(n) + ")");
    }
    if (k.i >= k.j) throw Error("compute_quadrons: " + contact_label(c, k) + ": need i < j");
    if (!std::isfinite(k.nx) || !std::isfinite(k.ny) || !std::isfinite(k.overlap) ||
        !std::isfinite(k.fn) || !std::isfinite(k.ft) || !std::isfinite(k.mr)) {
      throw Error("compute_quadrons: " + contact_label(c, k) + ": non-finite value");
    }
    if (!std::isfinite(x[k.i]) || !std::isfinite(y[k.i]) || !std::isfinite(x[k.j]) ||
        !std::isfinite(y[k.j])) {
      throw Error("compute_quadrons: " + contact_label(c, k) + ": non-finite particle position");
    }
  }
}

// Component label of every particle by union-find over the network contacts;
// labels are compact and numbered by their smallest particle index.
int label_components(std::size_t n, std::span<const Contact> contacts,
                     const std::vector<std::uint8_t>& network,
                     const std::vector<std::uint8_t>& alive, std::vector<std::int32_t>& label) {
  std::vector<std::int32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](std::int32_t a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  };
  for (std::size_t c = 0; c < contacts.size(); ++c) {
    if (!network[c]) continue;
    const std::int32_t a = find(contacts[c].i), b = find(contacts[c].j);
    // Root at the smaller index, so labels do not depend on the contact order.
    if (a < b) parent[b] = a;
    if (b < a) parent[a] = b;
  }
  label.assign(n, -1);
  std::vector<std::int32_t> root_label(n, -1);
  int count = 0;
  for (std::size_t p = 0; p < n; ++p) {
    if (!alive[p]) continue;
    const std::int32_t r = find(static_cast<std::int32_t>(p));
    if (root_label[r] < 0) root_label[r] = count++;
    label[p] = root_label[r];
  }
  return count;
}

}  // namespace

double QuadronTessellation::tessellation_rel_error() const {
  if (boundary_area <= 0) return 0;
  return std::abs(total_area - boundary_area) / boundary_area;
}

double QuadronTessellation::particle_area_excess() const {
  if (boundary_area <= 0) return 0;
  return particle_area / boundary_area - 1;
}

double QuadronTessellation::overlap_fraction() const {
  return abs_area > 0 ? overlap_area / abs_area : 0;
}

double QuadronTessellation::nonconvex_fraction() const {
  return abs_area > 0 ? nonconvex_area / abs_area : 0;
}

void compute_quadrons(std::span<const double> x, std::span<const double> y,
                      std::span<const double> radius, std::span<const Contact> contacts,
                      QuadronTessellation& out) {
  const std::size_t n = x.size();
  const std::size_t m = contacts.size();
  validate(n, x, y, radius, contacts);

  // Contacts per particle (all of them) as a CSR adjacency in list order.
  out.coordination.assign(n, 0);
  for (const Contact& k : contacts) {
    ++out.coordination[k.i];
    ++out.coordination[k.j];
  }
  std::vector<std::int32_t> adj_first(n + 1, 0), adj(2 * m);
  for (std::size_t p = 0; p < n; ++p) adj_first[p + 1] = adj_first[p] + out.coordination[p];
  {
    std::vector<std::int32_t> fill(adj_first.begin(), adj_first.end() - 1);
    for (std::size_t c = 0; c < m; ++c) {
      adj[fill[contacts[c].i]++] = static_cast<std::int32_t>(c);
      adj[fill[contacts[c].j]++] = static_cast<std::int32_t>(c);
    }
  }

  // Rattlers: peel particles with < 2 live contacts until none is left (the
  // 2-core of the contact graph is unique, so the peeling order is free).
  std::vector<std::int32_t> degree(out.coordination.begin(), out.coordination.end());
  std::vector<std::uint8_t> alive(n, 1);
  std::vector<std::int32_t> stack;
  for (std::size_t p = 0; p < n; ++p) {
    if (degree[p] < 2) {
      alive[p] = 0;
      stack.push_back(static_cast<std::int32_t>(p));
    }
  }
  while (!stack.empty()) {
    const std::int32_t p = stack.back();
    stack.pop_back();
    for (std::int32_t a = adj_first[p]; a < adj_first[p + 1]; ++a) {
      const Contact& k = contacts[adj[a]];
      const std::int32_t q = k.i == p ? k.j : k.i;
      if (alive[q] && --degree[q] < 2) {
        alive[q] = 0;
        stack.push_back(q);
      }
    }
  }
  out.rattler.assign(n, 0);
  for (std::size_t p = 0; p < n; ++p) out.rattler[p] = alive[p] ? 0 : 1;
  out.network_contact.assign(m, 0);
  for (std::size_t c = 0; c < m; ++c) {
    out.network_contact[c] = (alive[contacts[c].i] && alive[contacts[c].j]) ? 1 : 0;
  }

  // Contact points c = x_i + (r_i - overlap/2) n (rubble/contact.hpp).
  std::vector<double> cpx(m), cpy(m);
  for (std::size_t c = 0; c < m; ++c) {
    const Contact& k = contacts[c];
    const double reach = radius[k.i] - 0.5 * k.overlap;
    cpx[c] = x[k.i] + reach * k.nx;
    cpy[c] = y[k.i] + reach * k.ny;
  }

  // Network incidences grouped by particle and sorted anticlockwise; ties
  // (coincident directions, only in broken input) fall back to the contact
  // index so the order is total and deterministic.
  out.particle_first.assign(n + 1, 0);
  for (std::size_t p = 0; p < n; ++p) {
    out.particle_first[p + 1] = out.particle_first[p] + (alive[p] ? degree[p] : 0);
  }
  const std::size_t edges = static_cast<std::size_t>(out.particle_first[n]);
  std::vector<Incidence> inc(edges);
  std::vector<std::int32_t> inc_i(m, -1), inc_j(m, -1);  // incidence of contact c at i / at j
  for (std::size_t p = 0; p < n; ++p) {
    if (!alive[p]) continue;
    std::int32_t f = out.particle_first[p];
    for (std::int32_t a = adj_first[p]; a < adj_first[p + 1]; ++a) {
      const std::int32_t c = adj[a];
      if (!out.network_contact[c]) continue;
      const Contact& k = contacts[c];
      const double s = k.i == static_cast<std::int32_t>(p) ? 1.0 : -1.0;
      inc[f++] = Incidence{c, s > 0 ? k.j : k.i, s * k.nx, s * k.ny};
    }
    std::sort(inc.begin() + out.particle_first[p], inc.begin() + out.particle_first[p + 1],
              [](const Incidence& u, const Incidence& v) {
                const int hu = half_plane(u.dx, u.dy), hv = half_plane(v.dx, v.dy);
                if (hu != hv) return hu < hv;
                const double cr = cross(u.dx, u.dy, v.dx, v.dy);
                if (cr != 0) return cr > 0;
                return u.contact < v.contact;
              });
    for (std::int32_t e = out.particle_first[p]; e < out.particle_first[p + 1]; ++e) {
      const std::int32_t c = inc[e].contact;
      // A pair listed twice has two equal directions, hence adjacent entries.
      if (e > out.particle_first[p] && inc[e - 1].other == inc[e].other) {
        throw Error("compute_quadrons: " + contact_label(static_cast<std::size_t>(c), contacts[c]) +
                    ": the pair is listed twice");
      }
      if (contacts[c].i == static_cast<std::int32_t>(p)) {
        inc_i[c] = e;
      } else {
        inc_j[c] = e;
      }
    }
  }

  // Particle centroids: mean of the network contact points, summed anticlockwise.
  out.centroid_x.assign(n, kNaN);
  out.centroid_y.assign(n, kNaN);
  std::vector<std::int32_t> owner(edges);
  for (std::size_t p = 0; p < n; ++p) {
    if (!alive[p]) continue;
    double sx = 0, sy = 0;
    for (std::int32_t e = out.particle_first[p]; e < out.particle_first[p + 1]; ++e) {
      sx += cpx[inc[e].contact];
      sy += cpy[inc[e].contact];
      owner[e] = static_cast<std::int32_t>(p);
    }
    const double cnt = static_cast<double>(out.particle_first[p + 1] - out.particle_first[p]);
    out.centroid_x[p] = sx / cnt;
    out.centroid_y[p] = sy / cnt;
  }

  // Edge e of particle p runs from its contact e to the next one anticlockwise.
  auto succ = [&](std::int32_t e) {
    const std::int32_t p = owner[e];
    return e + 1 < out.particle_first[p + 1] ? e + 1 : out.particle_first[p];
  };
  // Face rule: edge e of p ends at contact c with q; the face continues with
  // q's edge that starts at c. Each incidence has one successor and one
  // predecessor under this map, so faces are its cycles.
  auto next = [&](std::int32_t e) {
    const std::int32_t c = inc[succ(e)].contact;
    return contacts[c].i == owner[e] ? inc_j[c] : inc_i[c];
  };

  // Traverse the faces in order of their smallest edge.
  std::vector<std::int32_t> component;
  out.components = label_components(n, contacts, out.network_contact, alive, component);
  std::vector<std::int32_t> face_of(edges, -1);
  out.cells.clear();
  out.face_edges.clear();
  out.face_edges.reserve(edges);
  for (std::size_t start = 0; start < edges; ++start) {
    if (face_of[start] >= 0) continue;
    Cell cell;
    cell.first = static_cast<std::int32_t>(out.face_edges.size());
    cell.component = component[owner[start]];
    const auto face = static_cast<std::int32_t>(out.cells.size());
    std::int32_t e = static_cast<std::int32_t>(start);
    do {
      if (face_of[e] >= 0) {
        throw Error("compute_quadrons: inconsistent contact network at particle " +
                    std::to_string(owner[e]));
      }
      face_of[e] = face;
      out.face_edges.push_back(e);
      e = next(e);
    } while (e != static_cast<std::int32_t>(start));
    cell.count = static_cast<std::int32_t>(out.face_edges.size()) - cell.first;
    // Centroid = mean of the nodes; area by the shoelace formula about the
    // first node (differences keep the rounding relative to the cell size).
    const double x0 = cpx[inc[out.face_edges[cell.first]].contact];
    const double y0 = cpy[inc[out.face_edges[cell.first]].contact];
    double sx = 0, sy = 0, twice_area = 0;
    for (std::int32_t k = 0; k < cell.count; ++k) {
      const std::int32_t a = inc[out.face_edges[cell.first + k]].contact;
      const std::int32_t b = inc[succ(out.face_edges[cell.first + k])].contact;
      sx += cpx[a];
      sy += cpy[a];
      twice_area += cross(cpx[a] - x0, cpy[a] - y0, cpx[b] - x0, cpy[b] - y0);
    }
    cell.cx = sx / cell.count;
    cell.cy = sy / cell.count;
    cell.signed_area = 0.5 * twice_area;
    out.cells.push_back(cell);
  }

  // Outer boundary of each component: its face of largest positive area.
  std::vector<std::int32_t> outer_face(static_cast<std::size_t>(out.components), -1);
  for (std::size_t f = 0; f < out.cells.size(); ++f) {
    const Cell& cell = out.cells[f];
    std::int32_t& best = outer_face[cell.component];
    if (cell.signed_area > 0 && (best < 0 || cell.signed_area > out.cells[best].signed_area)) {
      best = static_cast<std::int32_t>(f);
    }
  }
  out.boundary_area = 0;
  out.void_cells = 0;
  out.inverted_cells = 0;
  for (std::size_t f = 0; f < out.cells.size(); ++f) {
    Cell& cell = out.cells[f];
    cell.outer = outer_face[cell.component] == static_cast<std::int32_t>(f);
    if (cell.outer) {
      out.boundary_area += cell.signed_area;
    } else {
      ++out.void_cells;
      if (cell.signed_area > 0) ++out.inverted_cells;
    }
  }

  // Quadrons: quadron e belongs to edge e (grouped by particle, anticlockwise).
  out.quadrons.resize(edges);
  out.area.assign(n, 0.0);
  out.signed_area.assign(n, 0.0);
  out.boundary.assign(n, 0);
  out.total_area = 0;
  out.abs_area = 0;
  out.overlap_area = 0;
  out.nonconvex_area = 0;
  for (std::size_t e = 0; e < edges; ++e) {
    Quadron& q = out.quadrons[e];
    const auto ei = static_cast<std::int32_t>(e);
    const std::int32_t p = owner[e];
    const Cell& cell = out.cells[face_of[e]];
    q.particle = p;
    q.cell = face_of[e];
    q.contact_a = inc[e].contact;
    q.contact_b = inc[succ(ei)].contact;
    q.ax = cpx[q.contact_a];
    q.ay = cpy[q.contact_a];
    q.bx = cpx[q.contact_b];
    q.by = cpy[q.contact_b];
    q.outer = cell.outer;
    // The closing quadron of an outer edge takes the edge midpoint as its
    // cell point, which makes it the triangle (P, a, b).
    const double cx = q.outer ? 0.5 * (q.ax + q.bx) : cell.cx;
    const double cy = q.outer ? 0.5 * (q.ay + q.by) : cell.cy;
    const double px = out.centroid_x[p], py = out.centroid_y[p];
    const double rx = q.bx - q.ax, ry = q.by - q.ay;  // r_q
    const double Rx = cx - px, Ry = cy - py;          // R_q
    q.area = 0.5 * cross(Rx, Ry, rx, ry);
    // A_q = area(P, a, b) + area(a, C, b): the slice of the particle's
    // contact polygon fanned from P plus the slice of the cell fanned from C.
    // The quadron overlaps its neighbours when a slice is inverted: C not
    // strictly on the cell side of a->b (the right; star-like or tortuous
    // cells) or P beyond it. It is convex when its diagonals cross, i.e. also
    // a, b on opposite sides of P->C. For a 2-contact particle P is on a->b
    // only up to rounding, hence the tolerance 1e-12 |r_q|^2 (the scale of
    // side_p) on that test.
    const double side_p = cross(rx, ry, px - q.ax, py - q.ay);
    const bool p_inside = side_p >= -1e-12 * (rx * rx + ry * ry);
    if (q.outer) {
      q.overlapping = !p_inside;
      q.convex = p_inside;
    } else {
      const double side_c = cross(rx, ry, cx - q.ax, cy - q.ay);
      const double side_a = cross(Rx, Ry, q.ax - px, q.ay - py);
      const double side_b = cross(Rx, Ry, q.bx - px, q.by - py);
      q.overlapping = !p_inside || !(side_c < 0);
      q.convex = !q.overlapping && side_a * side_b < 0;
    }
    // The particle's area counts each quadron's magnitude (the rule in
    // rubble/analysis.hpp): an overlapping quadron's sign does not cancel
    // its neighbours' area. A quadron whose cell point lies on its edge's
    // line has area 0 (exactly for the outer closing triangle of a
    // 2-contact particle, whose centroid is the edge midpoint), or rounding
    // noise where the point is on the line only up to rounding: below
    // 1e-12 |r_q|^2 (as above) it adds nothing, so that a degenerate
    // particle gets 0 (stress NaN), not a stress over rounding noise.
    out.signed_area[p] += q.area;
    if (std::abs(q.area) > 1e-12 * (rx * rx + ry * ry)) out.area[p] += std::abs(q.area);
    if (q.outer) out.boundary[p] = 1;
    out.total_area += q.area;
    out.abs_area += std::abs(q.area);
    if (q.overlapping) out.overlap_area += std::abs(q.area);
    if (!q.convex) out.nonconvex_area += std::abs(q.area);
  }
  out.nonpositive_area = 0;
  out.nonpositive_signed_area = 0;
  out.particle_area = 0;
  for (std::size_t p = 0; p < n; ++p) {
    if (!alive[p]) continue;
    out.particle_area += out.area[p];
    if (!(out.area[p] > 0)) ++out.nonpositive_area;
    if (!(out.signed_area[p] > 0)) ++out.nonpositive_signed_area;
  }
}

}  // namespace rubble
