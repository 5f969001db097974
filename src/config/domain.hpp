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
// R* = a / 4. Tension needs a cohesion, which only a liquid gives
// (dynamics/capillary.hpp): a configured stress must be positive (each key's
// own range says so), and a run of a wet packing may ask a tension up to
// largest_cohesion().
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
/// The largest tension [Pa] the liquid `c` can hold grains of diameter `a`
/// together with: Rumpf's estimate of the tensile strength, sigma_t = Phi z
/// F / (pi a^2) (Rumpf 1962, for spheres bound at their contacts by a force
/// F), at its bounds: Phi = 0.74, z = 12 (the densest packing of spheres, every
/// neighbour bridged) and F = 2 pi (a / 2) gamma cos(theta), the pull of a
/// bridge at contact. 0 when dry. Any wet packing's strength is below it.
[[nodiscard]] double largest_cohesion(const CapillaryParams& c, double a);

/// The same for the configuration's grains.
[[nodiscard]] std::string stress_domain_error(const Config& c, double stress, std::string_view name);

}  // namespace packwave
