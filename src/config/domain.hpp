// The model's domain: the stresses the contact law can vouch for
// (docs/model_choices.md, "The model's domain"). Hertz's law holds while the
// contact radius is small against the grains' (small strains); a stress is
// refused whose mean overlap would exceed validation.max_mean_overlap
// diameters even in a dense, well-coordinated packing of equal grains of the
// configured diameter, z = 6 contacts per grain at Phi = 0.64 (the most
// contacts and the densest packing of the model's states: any other state has
// larger overlaps at that stress). The mean contact force at a mean stress
// sigma is F = pi a^2 sigma / (z Phi) (sigma = z Phi <F> / (pi a^2) for equal
// spheres, docs/physics.md section 6), its overlap F's Hertzian one with
// R* = a / 4. Tension needs a cohesion, which no contact law here has: a
// stress must be positive (each key's own range says so).
#pragma once

#include <string>
#include <string_view>

#include "config/config.hpp"

namespace packwave {

/// The mean overlap over the diameter of that packing at `stress` [Pa] (header) [-].
[[nodiscard]] double dense_mean_overlap(const Material& m, double stress);

/// The largest stress of the domain, where dense_mean_overlap reaches
/// `max_mean_overlap` (validation.max_mean_overlap) [Pa].
[[nodiscard]] double max_model_stress(const Material& m, double max_mean_overlap);

/// Empty, or why `stress` asked by `name` (a key or an option) is outside the
/// domain of grains of `m`.
[[nodiscard]] std::string stress_domain_error(const Material& m, double max_mean_overlap, double stress,
                                              std::string_view name);
/// The same for the configuration's grains.
[[nodiscard]] std::string stress_domain_error(const Config& c, double stress, std::string_view name);

}  // namespace packwave
