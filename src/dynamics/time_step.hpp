// The stable time step of the velocity-Verlet integration (docs/model_choices.md,
// "Time step"):
//     dt = dt_factor sqrt(m_min / K_N(F_max)),   F_max = force_factor <F>(P_max),
// a fraction of the oscillation time of the stiffest contact expected up to
// the pressure P_max, <F> = pi a^2 P / (z Phi) the mean contact force of a dense
// packing (dynamics/cell_control.hpp).
#pragma once

#include "contact/hertz_mindlin.hpp"
#include "core/material.hpp"

namespace packwave {

/// [s]; min_radius [m], max_pressure [Pa].
[[nodiscard]] double stable_time_step(const Material& material, const HertzMindlinParams& law,
                                      double min_radius, double max_pressure, double dt_factor,
                                      double force_factor);

}  // namespace packwave
