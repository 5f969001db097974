#include "dynamics/cell_control.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "contact/hertz_mindlin.hpp"

namespace packwave {

namespace {
constexpr double kDenseCoordination = 6.0;
constexpr double kDenseSolidFraction = 0.64;
}  // namespace

CellDrive CellDrive::isotropic_pressure(double pressure) {
  CellDrive d;
  d.mode = {AxisControl::Stress, AxisControl::Stress, AxisControl::Stress};
  d.target_stress = Vec3::Constant(pressure);
  return d;
}

CellDrive CellDrive::isotropic_strain_rate(double rate) {
  CellDrive d;  // strain control on every axis
  d.prescribed_rate = Mat3::Identity() * rate;
  return d;
}

bool CellDrive::any_stress_axis() const {
  return std::any_of(mode.begin(), mode.end(), [](AxisControl m) { return m == AxisControl::Stress; });
}

double CellDrive::largest_target() const {
  double p = 0.0;
  for (int a = 0; a < 3; ++a)
    if (mode[a] == AxisControl::Stress) p = std::max(p, std::abs(target_stress[a]));
  return p;
}

CellLawScales cell_law_scales(const CellControl& control, const Material& material) {
  const double p_ref = control.law.reference_pressure_for(control.drive);
  CellLawScales s;
  s.rate_cap = p_ref > 0.0 ? material.strain_rate_for_inertia(control.law.max_inertia_number, p_ref) : 0.0;
  s.bulk_estimate = p_ref > 0.0 ? expected_bulk_modulus(material, p_ref) : 0.0;
  return s;
}

Mat3 cell_velocity_gradient(const CellControl& control, const CellLawScales& scales, const Mat3& stress,
                            const PeriodicCell& cell, double sample_mass, const Mat3& previous_rate,
                            double dt) {
  const CellDrive& drive = control.drive;
  const CellLaw& law = control.law;
  Mat3 L = drive.prescribed_rate;
  if (!drive.any_stress_axis()) return L;
  const double cap = scales.rate_cap;
  const double b_est = scales.bulk_estimate;
  const double density = sample_mass / cell.volume();
  // Explicit push by the stress gap, then the implicit damping: of the whole
  // rate with damping_ratio, or, when the shape changes have their own ratio,
  // of the mean over the stress axes with damping_ratio and of each axis's
  // departure from that mean with deviatoric_damping_ratio.
  std::array<double, 3> rate{};
  std::array<double, 3> root{};
  std::array<double, 3> loaded{};
  int count = 0;
  double mean = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (drive.mode[a] != AxisControl::Stress) continue;
    const double len = cell.matrix().col(a).norm();
    const double m_cell = law.mass_factor * density * len * len;
    const double target = drive.target_stress[a];
    loaded[a] = target > 0.0 ? std::clamp(stress(a, a) / target, 0.0, 1.0) : 1.0;
    root[a] = std::sqrt(b_est / m_cell);
    rate[a] = previous_rate(a, a) + dt * (stress(a, a) - target) / m_cell;
    mean += rate[a];
    ++count;
  }
  mean /= count;
  const bool split = count > 1 && law.deviatoric_damping_ratio != law.damping_ratio;
  // gamma_a = 2 ratio sqrt(B_est / M_a) (sigma_aa / target, clipped): see the header.
  const auto gamma = [&](int a, double ratio) { return 2.0 * ratio * root[a] * loaded[a]; };
  // The mean is damped with the mean of the axes' gamma_a, so that unequal
  // cell masses do not feed the mean part into the shape changes.
  double mean_gamma = 0.0;
  if (split)
    for (int a = 0; a < 3; ++a)
      if (drive.mode[a] == AxisControl::Stress) mean_gamma += gamma(a, law.damping_ratio) / count;
  for (int a = 0; a < 3; ++a) {
    if (drive.mode[a] != AxisControl::Stress) continue;
    const double r = split ? mean / (1.0 + dt * mean_gamma) +
                                 (rate[a] - mean) / (1.0 + dt * gamma(a, law.deviatoric_damping_ratio))
                           : rate[a] / (1.0 + dt * gamma(a, law.damping_ratio));
    L(a, a) = std::clamp(r, -cap, cap);
  }
  return L;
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
