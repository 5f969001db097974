#include "dynamics/cell_control.hpp"

#include <cmath>
#include <numbers>

#include "contact/hertz_mindlin.hpp"

namespace packwave {

namespace {
constexpr double kDenseCoordination = 6.0;
constexpr double kDenseSolidFraction = 0.64;
}  // namespace

CellControl CellControl::isotropic_pressure(double pressure, double max_inertia_number) {
  CellControl c;
  c.mode = {AxisControl::Stress, AxisControl::Stress, AxisControl::Stress};
  c.target_stress = Vec3::Constant(pressure);
  c.max_inertia_number = max_inertia_number;
  return c;
}

bool CellControl::any_stress_axis() const {
  for (auto m : mode)
    if (m == AxisControl::Stress) return true;
  return false;
}

double CellControl::effective_reference_pressure() const {
  if (reference_pressure > 0.0) return reference_pressure;
  double p = 0.0;
  for (int a = 0; a < 3; ++a)
    if (mode[a] == AxisControl::Stress) p = std::max(p, std::abs(target_stress[a]));
  return p;
}

double expected_mean_contact_force(const Material& material, double pressure) {
  const double a = material.diameter;
  return std::numbers::pi * a * a * pressure / (kDenseCoordination * kDenseSolidFraction);
}

double expected_bulk_modulus(const Material& material, double pressure) {
  HertzMindlinParams law;
  law.plane_strain_modulus = material.plane_strain_modulus();
  const double a = material.diameter;
  const double r_star = 0.25 * a;
  const double f = expected_mean_contact_force(material, pressure);
  const double kn = law.normal_stiffness(r_star, law.overlap_for_force(r_star, f));
  return kDenseCoordination * kDenseSolidFraction * kn / (3.0 * std::numbers::pi * a);
}

}  // namespace packwave
