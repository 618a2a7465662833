// rubble/material.hpp — particle material (paper Table 1) and the contact
// coefficients derived from it.
#pragma once

namespace rubble {

// Material of the spheres. Defaults are Table 1 of Huang et al. (the
// force-chains paper): basalt-like rock.
struct Material {
  double youngs_modulus = 5e9;  // E (Pa)
  double poisson_ratio = 0.3;   // nu (-)
  double friction = 1.0;        // mu, Coulomb coefficient (-)
  double restitution_n = 0.4;   // eps_n, normal restitution in (0, 1]
  double restitution_s = 0.4;   // eps_s, tangential restitution in (0, 1]
  double shape_beta = 0.8;      // beta, rolling shape parameter (-)
  double density = 3400.0;      // rho (kg/m^3)
};

// Throws rubble::Error naming the field when a value is out of range
// (E, rho > 0; 0 <= nu < 0.5; mu >= 0; eps in (0, 1]; beta >= 0).
void validate(const Material& material);

// Effective moduli of two spheres of the same material (paper Sec. 2.3):
//   1/E* = (1-nu^2)/E + (1-nu^2)/E,   1/G* = 2(2-nu)(1+nu)/E * 2.
double effective_youngs(const Material& material);
double effective_shear(const Material& material);

// Mass m = rho 4/3 pi r^3 and moment of inertia J = 2/5 m r^2 of a sphere.
double sphere_mass(const Material& material, double radius);
double sphere_inertia(const Material& material, double radius);

// Dimensionless damping constant A of the Hertzian dashpot
//   gamma = A * sqrt(m_eff * dF/d(delta)),
// chosen so that a binary collision with the normal force clipped at zero
// (no attraction) rebounds with exactly the given restitution. Because the
// Hertz + delta^(1/4) dashpot equation is scale free, A does not depend on
// speed, sizes or modulus; it is found once by bisection on the
// nondimensional equation x'' = -x^(3/2) - A sqrt(3/2) x^(1/4) x'.
// restitution == 1 gives 0. Memoised; thread safe.
double hertz_damping_constant(double restitution);

// Hertz collision time and maximum overlap of a head-on elastic collision of
// two spheres of radii r1, r2 at relative speed v (Johnson 1985):
//   t_c = 2.87 (m*^2 / (R* E*^2 v))^(1/5),
//   delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5).
double hertz_contact_time(const Material& material, double r1, double r2, double speed);
double hertz_max_overlap(const Material& material, double r1, double r2, double speed);

}  // namespace rubble
