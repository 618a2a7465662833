// world_analysis.cpp — structure input and stress of a World's state.
#include "rubble/world_analysis.hpp"

namespace rubble {

StructureInput structure_input(const World& world, const Units& units) {
  const StateView s = world.state();
  return StructureInput{s.x,     s.y,      s.radius,         s.mass, s.inertia,
                        s.omega, s.torque, world.contacts(), units};
}

void frame_stress(const World& world, std::vector<double>& stress,
                  std::vector<std::int32_t>& coordination) {
  const StateView s = world.state();
  QuadronTessellation tess;
  compute_quadrons(s.x, s.y, s.radius, world.contacts(), tess);
  stress.assign(4 * s.size(), 0.0);
  particle_stress({s.radius, s.inertia, s.omega, s.torque, world.contacts()}, tess.area, 1.0,
                  stress);
  coordination.assign(tess.coordination.begin(), tess.coordination.end());
}

}  // namespace rubble
