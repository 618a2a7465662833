// aggregate_writer.cpp — write_aggregate(): an aggregate file, a record of
// one frame with the checkpoint and the structure of the packing.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "rubble/analysis.hpp"
#include "rubble/record.hpp"
#include "rubble/units.hpp"
#include "rubble/world_analysis.hpp"

namespace rubble {

namespace {

std::string fixed6(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6f", v);
  return buf;
}

}  // namespace

AggregateSummary write_aggregate(const World& world, RecordMeta meta, const std::string& path,
                                 bool overwrite) {
  // Structure of the result (paper checks: filling 0.75-0.79, Z > 3).
  AggregateSummary sum;
  const StateView s = world.state();
  sum.units = compute_units(s.x, s.y, s.radius, s.mass, world.def().gravitational_constant);
  const StructureReport st = analyze_structure(structure_input(world, sum.units), {});
  sum.filling_fraction = st.filling_fraction;
  sum.filling_fraction_hull = st.filling_fraction_hull;
  sum.coordination_no_rattlers = st.coordination_no_rattlers;
  sum.rattlers = st.rattlers;

  meta.units = sum.units;
  meta.extra["filling_fraction"] = fixed6(st.filling_fraction);
  meta.extra["filling_fraction_hull"] = fixed6(st.filling_fraction_hull);
  meta.extra["coordination_no_rattlers"] = fixed6(st.coordination_no_rattlers);
  meta.extra["particle_order"] = "spatial";
  std::vector<double> stress;
  std::vector<std::int32_t> coordination;
  frame_stress(world, stress, coordination);
  RecordWriter rec(path, meta, world, {true, true, true}, overwrite);
  rec.append_frame(world, &stress, &coordination);
  rec.write_checkpoint(world);
  rec.close();
  return sum;
}

}  // namespace rubble
