// What a packing's liquid is, as a value without the engine (the
// configuration's [capillary] holds one): dynamics/capillary.hpp says how the
// bridges use it, docs/physics.md section 14 why.
#pragma once

#include <optional>
#include <string>

#include "contact/liquid_bridge.hpp"

namespace packwave {

struct CapillaryParams {
  /// w: volume of liquid per volume of solid on every grain [-]; 0: dry.
  double liquid_content = 0.0;
  LiquidBridgeParams bridge;  ///< gamma, theta, the law (contact/liquid_bridge.hpp)
  [[nodiscard]] bool active() const { return liquid_content > 0.0; }
  /// L = w (4/3) pi r^3: the liquid a grain of radius r carries [m^3].
  [[nodiscard]] double grain_liquid(double radius) const;
  /// The rupture distance of the largest bridge the rule makes, 2 L(r_max) [m].
  [[nodiscard]] double largest_rupture_distance(double max_radius) const;
};

/// The largest liquid content the pendular law is made for [-]: a *choice*
/// (docs/physics.md, section 14). Scheel et al. (Nature Materials 7, 189
/// (2008)) see the bridges of glass beads merge into larger clusters above
/// a liquid content near 2.4 % of the sample's volume, about 4 % of the
/// solid's at Phi 0.6 (as we read them; not checked against the paper's text).
inline constexpr double kPendularLiquidContent = 0.04;

/// What is physically wrong with `p`, or nothing: a liquid content in [0,
/// kPendularLiquidContent], and with liquid a surface tension in (0, 1] N/m
/// and a contact angle in [0, pi/2] (contact/liquid_bridge.hpp).
[[nodiscard]] std::optional<std::string> capillary_error(const CapillaryParams& p);

}  // namespace packwave
