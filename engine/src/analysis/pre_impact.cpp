// pre_impact.cpp — the pre-impact state of a propagation analysis and the
// setup built from it: the one place a PropagationSetup is filled.
#include "rubble/analysis.hpp"

namespace rubble {

PreImpact pre_impact(const StructureInput& in, const StructureOptions& options) {
  PreImpact p;
  p.x.assign(in.x.begin(), in.x.end());
  p.y.assign(in.y.begin(), in.y.end());
  p.mass.assign(in.mass.begin(), in.mass.end());
  p.radius.assign(in.radius.begin(), in.radius.end());
  p.contacts.assign(in.contacts.begin(), in.contacts.end());
  p.units = in.units;
  p.structure = analyze_structure(in, options);
  return p;
}

PropagationSetup propagation_setup(const PreImpact& pre, double dt, int impact_particle,
                                   const double impact_direction[2], double u_impact,
                                   double impact_time) {
  PropagationSetup ps;
  ps.x = pre.x;
  ps.y = pre.y;
  ps.mass = pre.mass;
  ps.radius = pre.radius;
  ps.pre_trace = pre.structure.trace;
  ps.pre_coordination = pre.structure.tessellation.coordination;
  // Contacts already failing at rest are not failures of the response.
  ps.pre_contacts = pre.contacts;
  ps.units = pre.units;
  ps.dt = dt;
  ps.impact_time = impact_time;
  ps.impact_particle = impact_particle;
  ps.impact_dir_x = impact_direction[0];
  ps.impact_dir_y = impact_direction[1];
  ps.u_impact = u_impact;
  return ps;
}

}  // namespace rubble
