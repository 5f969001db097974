// Pendular liquid bridges: capillary adhesion between two grains, or a grain
// and a wall (../shared/MODEL.md, section 11; docs/physics.md, section 14).
//
// A bridge of liquid volume V between two surfaces at full surface gap s
// (negative in overlap), with the Derjaguin radius R = 2 R_1 R_2 / (R_1 + R_2)
// (R = 2 R_1 against a plane, R_2 infinite), surface tension gamma and contact
// angle theta (two surfaces: the mean of their angles, never the product),
// pulls them together with a force of magnitude
//
//   willett      F = 2 pi R gamma cos(theta) / (1 + 1.05 s^ + 2.5 s^^2),
//                s^ = s sqrt(R / V)   (Willett et al., Langmuir 16, 9396
//                (2000), eqs. 12-13, written on their half gap S+ = s^ / 2 with
//                the coefficients 2.1 and 10: the same function; mixing one
//                form's coefficients with the other's gap is a known bug);
//   willett-fit  F = 2 pi R gamma exp(f1 - f2 exp(f3 ln S+ + f4 ln^2 S+)),
//                S+ = s^ / 2, f1..f4 polynomials in ln(V / R^3) whose
//                coefficients are quadratic in theta (radians; their appendix,
//                WillettFit below).
//
// In contact and in overlap (s <= 0) each law takes its value at s = 0: the
// constant 2 pi R gamma cos(theta), and 2 pi R gamma exp(f1) for the fit (its
// limit S+ -> 0 where f4 < 0, which holds over the fit's range:
// willett_fit_in_range). The bridge breaks past the rupture distance of Lian,
// Thornton & Adams (J. Colloid Interface Sci. 161, 138 (1993)),
// s_c = (1 + theta / 2) V^(1/3): the force is 0 for s > s_c and still F(s_c)
// at s_c. It forms when the surfaces touch: the hysteresis (no force on
// approach before contact) is the bridge's state, held by whoever holds the
// contacts; these functions are the force of a bridge that exists.
//
// Written once as templates on the number type, for one bridge (double) and
// for kLanes side by side (Lanes, contact/lanes.hpp), as the Hertz-Mindlin law.
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "contact/lanes.hpp"
#include "core/names.hpp"

namespace packwave {

enum class BridgeLaw { Willett, WillettFit };
template <>
struct EnumNames<BridgeLaw> {
  static constexpr std::string_view what = "bridge law";
  static constexpr std::array table{std::pair{BridgeLaw::Willett, "willett"},
                                    std::pair{BridgeLaw::WillettFit, "willett-fit"}};
};

struct LiquidBridgeParams {
  double surface_tension = 0.0;  ///< gamma [N/m]
  double contact_angle = 0.0;    ///< theta [rad], in [0, pi/2]
  BridgeLaw law = BridgeLaw::Willett;

  /// s_c = (1 + theta / 2) V^(1/3) [m] of a bridge of volume V [m^3].
  [[nodiscard]] double rupture_distance(double volume) const;
};

/// R = 2 R_1 R_2 / (R_1 + R_2) [m]; a plane (r2 infinite) gives 2 R_1.
[[nodiscard]] double derjaguin_radius(double r1, double r2);

/// The coefficients of Willett et al.'s fit at one contact angle: f_k =
/// sum_n c[k][n] L^n, L = ln(V / R^3) (f2 and f4 stop at L^2).
struct WillettFit {
  std::array<std::array<double, 4>, 4> c{};
};
[[nodiscard]] WillettFit willett_fit(double contact_angle);

/// Whether packwave holds the fit good for V / R^3 = v_star and theta, and a
/// sentence saying why not otherwise: a *choice* (docs/physics.md, section
/// 14), 1e-5 <= V* <= 0.1 and theta <= 50 degrees, the volumes and angles we
/// read the fit to have been made for (not confirmed against the paper's
/// text), and f4 < 0, without which it has no value at contact.
[[nodiscard]] std::optional<std::string> willett_fit_out_of_range(double v_star, double contact_angle);

/// What a bridge's force depends on besides its gap, fixed while its volume
/// and radius are: computed once per bridge (the engine keeps it while the
/// bridge lasts, dynamics/capillary.hpp), so that each evaluation costs a
/// rational function (willett) or two exponentials (willett-fit).
template <class T>
struct BridgeShape {
  T scale;           ///< 2 pi R gamma cos(theta) (willett) or 2 pi R gamma (willett-fit) [N]
  T inverse_length;  ///< sqrt(R / V) [1/m]: s^ = s sqrt(R / V)
  T rupture;         ///< s_c = (1 + theta / 2) V^(1/3) [m]
  T f1, f2, f3, f4;  ///< the fit's exponents at L = ln(V / R^3) (willett-fit only)
};

template <class T>
[[nodiscard, gnu::always_inline]] inline BridgeShape<T> bridge_shape(const LiquidBridgeParams& p,
                                                                     const WillettFit& fit, T radius,
                                                                     T volume) {
  BridgeShape<T> b;
  const T zero = T{} * 0.0;
  b.inverse_length = lane_sqrt(radius / volume);
  b.rupture = (1.0 + 0.5 * p.contact_angle) * lane_cbrt(volume);
  const T scale = (2.0 * std::numbers::pi * p.surface_tension) * radius;
  b.f1 = b.f2 = b.f3 = b.f4 = zero;
  if (p.law == BridgeLaw::Willett) {
    b.scale = scale * std::cos(p.contact_angle);
  } else {
    b.scale = scale;
    const T L = lane_log(volume / (radius * radius * radius));
    auto poly = [&](const std::array<double, 4>& c) { return c[0] + L * (c[1] + L * (c[2] + L * c[3])); };
    b.f1 = poly(fit.c[0]), b.f2 = poly(fit.c[1]), b.f3 = poly(fit.c[2]), b.f4 = poly(fit.c[3]);
  }
  return b;
}

/// F / q for a bridge of shape b at full gap s [m] (negative in overlap),
/// F its force: its magnitude, attractive, 0 past the rupture distance. With
/// q = |r_ij| it is what a pull along r_ij is made of, F r / |r| = (F / q) r,
/// the willett law's one division taking q in (dynamics/capillary.cpp); with
/// q = 1 it is F itself (bridge_force, below: the same bits, since x / 1 and
/// x * 1 are x).
template <class T>
[[nodiscard, gnu::always_inline]] inline T bridge_force_over(const LiquidBridgeParams& p,
                                                             const BridgeShape<T>& b, T gap, T q) {
  using Mask = decltype(T{} < T{});
  const T zero = T{} * 0.0;
  const T s = select(gap > 0.0, gap, zero);  // in contact: the value at s = 0
  const T s_hat = s * b.inverse_length;
  T f;
  if (p.law == BridgeLaw::Willett) {
    f = b.scale / ((1.0 + s_hat * (1.05 + 2.5 * s_hat)) * q);
  } else {
    const T s_plus = 0.5 * s_hat;
    const Mask apart = s_plus > 0.0;
    const T ls = lane_log(select(apart, s_plus, zero + 1.0));
    const T decay = select(apart, b.f2 * lane_exp(ls * (b.f3 + b.f4 * ls)), zero);
    f = b.scale * lane_exp(b.f1 - decay) / q;
  }
  return select(gap > b.rupture, zero, f);
}

/// The force [N] of a bridge of shape b at full gap s [m] (negative in
/// overlap): its magnitude, attractive, 0 past the rupture distance.
template <class T>
[[nodiscard, gnu::always_inline]] inline T bridge_force(const LiquidBridgeParams& p, const BridgeShape<T>& b,
                                                        T gap) {
  return bridge_force_over(p, b, gap, T{} * 0.0 + 1.0);
}

/// dF/ds [N/m] of a bridge of shape b at full gap s: the derivative of
/// bridge_force() (negative: the pull weakens as the surfaces part), 0 in
/// contact and overlap (the force is constant there) and past rupture. For
/// the stiffness matrix of a wet packing (elasticity/stiffness.hpp).
///   willett      dF/ds = -F k (1.05 + 5 s^) / (1 + 1.05 s^ + 2.5 s^^2),  k = sqrt(R / V)
///   willett-fit  dF/ds = -F f2 exp(f3 l + f4 l^2) (f3 + 2 f4 l) / s,  l = ln S+
[[nodiscard]] inline double bridge_stiffness(const LiquidBridgeParams& p, const BridgeShape<double>& b,
                                             double gap) {
  if (!(gap > 0.0) || gap > b.rupture) return 0.0;
  const double f = bridge_force(p, b, gap);
  const double s_hat = gap * b.inverse_length;
  if (p.law == BridgeLaw::Willett)
    return -f * b.inverse_length * (1.05 + 5.0 * s_hat) / (1.0 + s_hat * (1.05 + 2.5 * s_hat));
  const double l = std::log(0.5 * s_hat);
  return -f * b.f2 * std::exp(l * (b.f3 + b.f4 * l)) * (b.f3 + 2.0 * b.f4 * l) / gap;
}

/// The force [N] of a bridge of volume V [m^3] between surfaces at full gap
/// s [m] (negative in overlap) with Derjaguin radius R [m]: its magnitude,
/// attractive, 0 past the rupture distance.
template <class T>
[[nodiscard, gnu::always_inline]] inline T bridge_force(const LiquidBridgeParams& p, const WillettFit& fit,
                                                        T gap, T radius, T volume) {
  return bridge_force(p, bridge_shape(p, fit, radius, volume), gap);
}

/// One bridge between grains i and j (or i and a wall) at branch vector r
/// (from i to j, |r| the centres' distance; for a wall, the grain's distance to it
/// along its normal): the force on i, toward j, and its magnitude.
struct BridgeResult {
  bool attached = false;  ///< the gap is within the rupture distance
  double gap = 0.0;       ///< s = |r| - R_i - R_j [m]
  double force = 0.0;     ///< F [N], attractive
};
[[nodiscard]] BridgeResult liquid_bridge(const LiquidBridgeParams& p, double distance, double radius_i,
                                         double radius_j, double volume);

/// The bridge's parameters from a surface tension [N/m], a contact angle
/// [degrees] and a law's name, checked for physical sense: InputError naming
/// the argument (`surface_tension`: > 0 and at most 1 N/m, mercury's 0.49
/// being the largest of common liquids; `contact_angle`: in [0, 90] degrees,
/// the wetting angles of an attractive pendular bridge; `law`: one of the names).
[[nodiscard]] LiquidBridgeParams liquid_bridge_params(double surface_tension, double contact_angle_degrees,
                                                      std::string_view law);

/// The force [N] of each bridge i: full gap gap[i] [m], radii radius1[i],
/// radius2[i] [m] (infinite: a plane), volume[i] [m^3] (the Python door's
/// packwave.bridge_force). InputError naming the array and the index of the
/// first value without physical sense (a radius or volume not > 0, a gap not
/// finite, a bridge outside the fit's range for willett-fit).
[[nodiscard]] std::vector<double> bridge_forces(const LiquidBridgeParams& p, const std::vector<double>& gap,
                                                const std::vector<double>& radius1,
                                                const std::vector<double>& radius2,
                                                const std::vector<double>& volume);

}  // namespace packwave
