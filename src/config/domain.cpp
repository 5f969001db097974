#include "config/domain.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace packwave {

namespace {

constexpr double kDenseCoordination = 6.0;
constexpr double kDenseSolidFraction = 0.64;

}  // namespace

double dense_mean_overlap(const Material& m, double stress) {
  const double a = m.diameter;
  const double force = std::numbers::pi * a * a * stress / (kDenseCoordination * kDenseSolidFraction);
  HertzMindlinParams law;
  law.plane_strain_modulus = m.plane_strain_modulus();
  law.poisson_ratio = m.poisson_ratio;
  return law.overlap_for_force(0.25 * a, force) / a;
}

double max_model_stress(const Material& m, double max_mean_overlap) {
  // The overlap goes as sigma^(2/3): inverted from any reference stress.
  const double reference = 1e6;
  return reference * std::pow(max_mean_overlap / dense_mean_overlap(m, reference), 1.5);
}

std::string stress_domain_error(const Material& m, double max_mean_overlap, double stress,
                                std::string_view name) {
  const double limit = max_model_stress(m, max_mean_overlap);
  if (!(stress > limit)) return {};
  return fmt::format(
      "{}: {:.4g} Pa is beyond the model's domain (at most {:.4g} Pa: validation.max_mean_overlap {:g})",
      name, stress, limit, max_mean_overlap);
}

double largest_cohesion(const CapillaryParams& c, double a) {
  if (!c.active()) return 0.0;
  const double pull = std::numbers::pi * a * c.bridge.surface_tension * std::cos(c.bridge.contact_angle);
  return 0.74 * 12.0 * pull / (std::numbers::pi * a * a);
}

std::string stress_domain_error(const Config& c, double stress, std::string_view name) {
  return stress_domain_error(c.material, c.validation.max_mean_overlap, stress, name);
}

}  // namespace packwave
