// Simplified Hertz-Mindlin contact with Coulomb friction and normal viscous
// damping (docs/physics.md, section 2; Agnolin & Roux, Phys. Rev. E 76, 061302 (2007),
// section II and appendix A).
//
// For grains i, j with radii R_i, R_j, branch vector r_ij (from i to j),
// n = r_ij / |r_ij|, overlap h = R_i + R_j - |r_ij|, R* = R_i R_j / (R_i + R_j):
//
//   F_N^e = (2/3) E~ sqrt(R*) h^(3/2)                       Hertz normal force
//   K_N   = dF_N^e/dh = E~ sqrt(R* h)                       normal stiffness
//   K_T   = 2 (1 - nu) / (2 - nu) K_N                       Mindlin, no micro-slip
//   F_N^v = alpha_N dh/dt,  alpha_N = 2 zeta sqrt(m* K_N)   normal damping
//   F_N   = max(0, F_N^e + F_N^v)                           never attractive
//
// Tangential force F_T (the force that j exerts on i), updated incrementally:
//   1. carried into the new tangent plane, magnitude kept (objectivity);
//   2. scaled by K_T(new)/K_T(old) when K_T decreased (no energy created on
//      unloading; LAMMPS's mindlin_rescale/force);
//   3. F_T += K_T du_T, du_T = dt (v_c - (v_c.n) n), with the relative velocity
//      of the contact point v_c = v_j - v_i - (l_i omega_i + l_j omega_j) x n;
//   4. Coulomb: |F_T| <= mu F_N^e (sliding when the bound is reached).
//
// Lever arms l_i, l_j (a *choice*, LeverArm): the papers write the contact-point
// velocity with l = R. We default to the contact point in the middle of the
// overlap, l_i = R_i - h/2, l_j = R_j - h/2 (so l_i + l_j = |r_ij|): then a
// rigid rotation of the pair gives v_c = 0 exactly, which the objectivity
// requirement of docs/physics.md, section 2 asks for. With l = R, a rigid rotation by an angle
// theta adds K_T h theta ~ 1.2 F_N theta to F_T, an artefact of order one
// (see tests/unit/test_hertz_mindlin.cpp). The two agree as h/a -> 0.
//
// Forces on the grains: f_i = -F_N n + F_T, f_j = -f_i;
// torques: tau_i = l_i n x F_T, tau_j = l_j n x F_T.
#pragma once

#include <algorithm>
#include <cmath>

#include <type_traits>

#include "contact/lanes.hpp"
#include "core/names.hpp"
#include "core/types.hpp"

namespace packwave {

enum class LeverArm { ContactPoint, Radius };
/// contact.lever_arm of the configuration and of state files (io/state_file.hpp).
template <>
struct EnumNames<LeverArm> {
  static constexpr std::string_view what = "lever arm";
  static constexpr std::array table{std::pair{LeverArm::ContactPoint, "contact_point"},
                                    std::pair{LeverArm::Radius, "radius"}};
};

/// contact.tangential_unloading: step 2 of the tangential law (above). `Rescaled`
/// is the law of docs/physics.md (Agnolin & Roux 2007-I, App. A); `Kept` leaves
/// F_T as it is when K_T decreases, which creates elastic energy on unloading:
/// a diagnostic of what step 2 does (the strain probes' B against the stiffness
/// matrix, docs/physics.md, "The tangential rescaling and the B excess"), not a
/// law to make packings with. It is the grains' law with each other; the
/// grain-wall contacts (dynamics/walls.hpp) keep step 2.
enum class TangentialUnloading { Rescaled, Kept };
template <>
struct EnumNames<TangentialUnloading> {
  static constexpr std::string_view what = "tangential unloading";
  static constexpr std::array table{std::pair{TangentialUnloading::Rescaled, "rescaled"},
                                    std::pair{TangentialUnloading::Kept, "kept"}};
};

struct HertzMindlinParams {
  double plane_strain_modulus = 70e9 / (1 - 0.09);  ///< E~ = E / (1 - nu^2) [Pa]
  double poisson_ratio = 0.3;                       ///< nu [-]
  double friction = 0.3;                            ///< Coulomb coefficient mu [-]
  double damping_ratio = 0.98;                      ///< zeta, fraction of critical damping [-]
  LeverArm lever_arm = LeverArm::ContactPoint;
  TangentialUnloading tangential_unloading = TangentialUnloading::Rescaled;

  /// K_T / K_N = 2 (1 - nu) / (2 - nu) [-].
  [[nodiscard]] double tangential_ratio() const {
    return 2.0 * (1.0 - poisson_ratio) / (2.0 - poisson_ratio);
  }
  /// F_N^e(h) [N] for reduced radius r_star [m] and overlap h [m].
  [[nodiscard]] double normal_force(double r_star, double h) const;
  /// K_N(h) = E~ sqrt(R* h) [N/m].
  [[nodiscard]] double normal_stiffness(double r_star, double h) const;
  /// Overlap at which F_N^e = f [m] (inverse of normal_force).
  [[nodiscard]] double overlap_for_force(double r_star, double f) const;
  /// Elastic energy stored in the normal spring, (2/5) F_N^e h [J].
  [[nodiscard]] double normal_energy(double r_star, double h) const;
  /// Largest overlap of an undamped head-on impact at relative speed v [m/s]
  /// between grains of reduced mass m_star [kg]: (2/5) F_N^e h = m* v^2 / 2 [m].
  [[nodiscard]] double impact_overlap(double r_star, double m_star, double v) const;
};

/// The history a contact carries from step to step.
struct ContactHistory {
  Vec3 tangential_force = Vec3::Zero();  ///< F_T, force of j on i [N]
  double tangential_stiffness = 0.0;     ///< K_T at the last step [N/m]; 0 = new contact
};

/// What the law needs to know about a pair at one instant.
struct PairKinematics {
  Vec3 branch;             ///< r_ij, from the centre of i to (the image of) j [m]
  Vec3 relative_velocity;  ///< v_j - v_i, translational, affine part included [m/s]
  Vec3 omega_i;            ///< angular velocity of i [rad/s]
  Vec3 omega_j;            ///< angular velocity of j [rad/s]
  double radius_i;         ///< [m]
  double radius_j;         ///< [m]
  double reduced_mass;     ///< m* = m_i m_j / (m_i + m_j) [kg]
};

struct ContactResult {
  bool touching = false;  ///< h > 0
  Vec3 force_on_i = Vec3::Zero();
  Vec3 torque_i = Vec3::Zero();
  Vec3 torque_j = Vec3::Zero();
  double overlap = 0.0;         ///< h [m]
  double normal_elastic = 0.0;  ///< F_N^e [N]
  double normal_total = 0.0;    ///< F_N = max(0, F_N^e + F_N^v) [N]
  bool sliding = false;         ///< Coulomb bound reached at this step
  ContactHistory history;       ///< history after this step (reset when not touching)
};

/// Geometry of a contact from its branch vector: distance, normal, overlap and
/// lever arms, for one contact or lanes of them. The law computes its geometry
/// with this template, and so does whoever rebuilds a pair's force from its
/// normal and tangential parts (Simulation::pair_contact): both get the same bits.
template <class T>
struct GeometryT {
  T distance;       ///< |r_ij| [m]
  Vec3T<T> normal;  ///< n = r_ij / |r_ij|
  T overlap;        ///< h = R_i + R_j - |r_ij| [m]
  T lever_i;        ///< l_i [m]
  T lever_j;        ///< l_j [m]
};
template <class T>
[[nodiscard, gnu::always_inline]] inline GeometryT<T> geometry_of(const HertzMindlinParams& law,
                                                                  const Vec3T<T>& branch, T radius_i,
                                                                  T radius_j) {
  GeometryT<T> c;
  c.distance = lane_sqrt(dot(branch, branch));
  c.normal = (1.0 / c.distance) * branch;
  c.overlap = (radius_i + radius_j) - c.distance;
  c.lever_i = radius_i;
  c.lever_j = radius_j;
  if (law.lever_arm == LeverArm::ContactPoint) {
    c.lever_i -= 0.5 * c.overlap;
    c.lever_j -= 0.5 * c.overlap;
  }
  return c;
}

/// The geometry of one contact, with Eigen vectors.
struct ContactGeometry {
  double distance = 0.0;  ///< |r_ij| [m]
  Vec3 normal;            ///< n = r_ij / |r_ij|
  double overlap = 0.0;   ///< h = R_i + R_j - |r_ij| [m]
  double lever_i = 0.0;   ///< l_i [m]
  double lever_j = 0.0;   ///< l_j [m]
};
[[nodiscard, gnu::always_inline]] inline ContactGeometry contact_geometry(const HertzMindlinParams& law,
                                                                          const Vec3& branch, double radius_i,
                                                                          double radius_j) {
  const GeometryT<double> g =
      geometry_of(law, Vec3T<double>{branch.x(), branch.y(), branch.z()}, radius_i, radius_j);
  return {g.distance, Vec3(g.normal.x, g.normal.y, g.normal.z), g.overlap, g.lever_i, g.lever_j};
}

/// One contact, or kLanes contacts side by side (T = double or Lanes): what the
/// law needs, for a pair known to touch. The reduced radius is an input so
/// that a force pass can compute it once per pair and list build.
template <class T>
struct LawInput {
  Vec3T<T> branch;             ///< r_ij [m]
  Vec3T<T> relative_velocity;  ///< v_j - v_i, affine part included [m/s]
  Vec3T<T> omega_i, omega_j;   ///< [rad/s]
  T radius_i, radius_j;        ///< [m]
  T reduced_radius;            ///< R* = R_i R_j / (R_i + R_j) [m]
  T reduced_mass;              ///< m* [kg]
  Vec3T<T> tangential_force;   ///< F_T of the last step [N]
  T tangential_stiffness;      ///< K_T of the last step, 0 for a new contact [N/m]
};

template <class T>
struct LawOutput {
  Vec3T<T> force_on_i, torque_i, torque_j;
  Vec3T<T> normal;            ///< n, the unit normal from i to j (a bridge's pull on i is F n)
  Vec3T<T> tangential_force;  ///< history after this step
  T tangential_stiffness;
  T overlap, normal_elastic, normal_total;
  decltype(T{} < T{}) sliding;
};

/// The touching predicate: grains at branch vector r [m] with radii summing to
/// `radius_sum` [m] touch when |r| < R_i + R_j (h > 0), tested on the squares.
/// It is the one test of contact: the force pass, the law and every consumer of
/// the contacts (dynamics/contact_view.hpp) use it. sqrt(x^2) = x in IEEE
/// arithmetic, so a touching pair has h = R_i + R_j - |r| >= 0.
[[nodiscard, gnu::always_inline]] inline bool touching(const Vec3& r, double radius_sum) {
  return r.squaredNorm() < radius_sum * radius_sum;
}

/// R* = R_i R_j / (R_i + R_j), and m* likewise: the one expression of each.
[[nodiscard, gnu::always_inline]] inline double reduced_radius(double ri, double rj) {
  return ri * rj / (ri + rj);
}
[[nodiscard, gnu::always_inline]] inline double reduced_mass(double mi, double mj) {
  return mi * mj / (mi + mj);
}

/// The law for touching contacts (steps 1-4 of the header, then the normal
/// force), written once for T = double and T = Lanes. Branches of the scalar
/// instantiation and selects of the lane one compute the same values.
template <class T>
[[nodiscard, gnu::always_inline]] inline LawOutput<T> hertz_mindlin_touching(const HertzMindlinParams& law,
                                                                             const LawInput<T>& k,
                                                                             double dt) {
  using Mask = decltype(T{} < T{});
  const T zero = T{} * 0.0;
  const Vec3T<T> zero3{zero, zero, zero};
  const GeometryT<T> geo = geometry_of(law, k.branch, k.radius_i, k.radius_j);
  const Vec3T<T>& n = geo.normal;
  const T h = geo.overlap;
  const T li = geo.lever_i;
  const T lj = geo.lever_j;
  const T sqrt_rh = lane_sqrt(k.reduced_radius * h);
  const T kn = law.plane_strain_modulus * sqrt_rh;
  const T fne = (2.0 / 3.0) * kn * h;  // (2/3) E~ sqrt(R*) h^(3/2)
  const T kt = law.tangential_ratio() * kn;

  const Vec3T<T> vc = k.relative_velocity - cross(li * k.omega_i + lj * k.omega_j, n);
  const T vn = dot(vc, n);

  // 1. F_T into the new tangent plane, its magnitude kept: the factor
  // |F_T| / |F_T - (F_T.n) n| = (1 - x)^(-1/2), x = (F_T.n)^2 / |F_T|^2, is
  // 1 + x/2 + 3x^2/8 to within 0.32 x^3 (below one rounding for x < 1e-8, which
  // is nearly every step of a quasi-static contact: x ~ (rotation per step)^2);
  // the square root only for larger x.
  // One division gives both x and the ratio K_T / K_T(old) of step 2:
  // d = 1 / (|F_T|^2 K_T(old)). (For a new contact or |F_T| = 0, d is infinite
  // and the results below are not used.)
  const Vec3T<T>& ft0 = k.tangential_force;
  const T ktp = k.tangential_stiffness;
  const T mag2 = dot(ft0, ft0);
  const T c = dot(ft0, n);
  const Vec3T<T> ftr = ft0 - c * n;
  const T m2 = dot(ftr, ftr);
  const T d = 1.0 / (mag2 * ktp);
  const T x = (c * c) * (ktp * d);
  T factor = 1.0 + x * (0.5 + 0.375 * x);
  const Mask large = x >= 1e-8;
  if (any(large)) factor = select(large, lane_sqrt(mag2 / m2), factor);
  // |F_T| = 0, or F_T along n (m2 = 0): nothing to carry.
  const Mask carried = Mask((mag2 > 0.0) & (m2 > 0.0));
  // 2. Scaled by K_T / K_T(old) when K_T decreased (a factor 1 is exact).
  const T shrink = law.tangential_unloading == TangentialUnloading::Rescaled
                       ? select(kt < ktp, kt * (mag2 * d), zero + 1.0)
                       : zero + 1.0;
  Vec3T<T> ft = select(carried, shrink * (factor * ftr), zero3);
  ft = select(ktp > 0.0, ft, zero3);  // a new contact starts with no tangential force
  // 3. Elastic increment.
  ft = ft + (kt * dt) * (vc - vn * n);
  // 4. Coulomb (the square root only when some contact slides).
  const T bound = law.friction * fne;
  const T ft2 = dot(ft, ft);
  const Mask slide = ft2 > bound * bound;
  if (any(slide)) ft = select(slide, (bound / lane_sqrt(ft2)) * ft, ft);

  // Normal force with viscous damping; dh/dt = -v_c.n; never attractive.
  const T alpha = 2.0 * law.damping_ratio * lane_sqrt(k.reduced_mass * kn);
  const T fn_raw = fne - alpha * vn;
  const T fn = select(0.0 < fn_raw, fn_raw, zero);

  LawOutput<T> out;
  out.force_on_i = ft - fn * n;
  const Vec3T<T> nxft = cross(n, ft);
  out.torque_i = li * nxft;
  out.torque_j = lj * nxft;
  out.normal = n;
  out.tangential_force = ft;
  out.tangential_stiffness = kt;
  out.overlap = h;
  out.normal_elastic = fne;
  out.normal_total = fn;
  out.sliding = law.friction > 0.0 ? slide : Mask{};
  return out;
}

/// The law when only the elastic normal force is left: mu = 0, and no damping
/// force, either because zeta = 0 (the elastic gas of procedure C's mixing:
/// protocols/mixing.hpp) or because the contact is at rest (relative velocity
/// and both spins zero, as in an energy minimiser's evaluations:
/// protocols/enthalpy_minimiser.hpp). What is left of hertz_mindlin_touching
/// once its zero terms are dropped, in the same operations: Coulomb's bound
/// mu F_N^e = 0 cuts F_T to a zero, and alpha_N v_N is a zero, so F_T = 0 and
/// F_N = max(0, F_N^e). The same values; at rest and without a carried F_T the
/// same bits; otherwise a zero of F_T, and of what is made from it, may differ
/// in sign, which no sum that starts from +0 keeps (x + (-0) = x, +0 + (-0) =
/// +0): the force pass's forces, torques and stress are the same bits
/// (tests/unit/test_hertz_mindlin.cpp, "ElasticLawGivesTheValuesOfTheLaw").
/// Reads only the branch, the radii and R* of `k`: the pass gathers nothing
/// else for it (dynamics/force_pass.cpp).
template <class T>
[[nodiscard, gnu::always_inline]] inline LawOutput<T> hertz_mindlin_elastic(const HertzMindlinParams& law,
                                                                            const LawInput<T>& k) {
  using Mask = decltype(T{} < T{});
  const T zero = T{} * 0.0;
  const Vec3T<T> zero3{zero, zero, zero};
  const GeometryT<T> geo = geometry_of(law, k.branch, k.radius_i, k.radius_j);
  const T h = geo.overlap;
  const T kn = law.plane_strain_modulus * lane_sqrt(k.reduced_radius * h);
  const T fne = (2.0 / 3.0) * kn * h;
  const T fn = select(0.0 < fne, fne, zero);
  LawOutput<T> out;
  out.force_on_i = zero3 - fn * geo.normal;  // F_T - F_N n with F_T = +0
  const Vec3T<T> nxft = cross(geo.normal, zero3);
  out.torque_i = geo.lever_i * nxft;
  out.torque_j = geo.lever_j * nxft;
  out.normal = geo.normal;
  out.tangential_force = zero3;
  out.tangential_stiffness = law.tangential_ratio() * kn;
  out.overlap = h;
  out.normal_elastic = fne;
  out.normal_total = fn;
  out.sliding = Mask{};
  return out;
}

[[gnu::always_inline]] inline Vec3T<double> lanes_of(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
[[gnu::always_inline]] inline Vec3 vec_of(const Vec3T<double>& v) { return {v.x, v.y, v.z}; }

/// The law's input for one contact from its kinematics and history.
[[nodiscard, gnu::always_inline]] inline LawInput<double> law_input(const PairKinematics& k,
                                                                    const ContactHistory& previous) {
  return {lanes_of(k.branch),
          lanes_of(k.relative_velocity),
          lanes_of(k.omega_i),
          lanes_of(k.omega_j),
          k.radius_i,
          k.radius_j,
          reduced_radius(k.radius_i, k.radius_j),
          k.reduced_mass,
          lanes_of(previous.tangential_force),
          previous.tangential_stiffness};
}

/// Puts one contact's input into lane l of a batch.
[[gnu::always_inline]] inline void set_lane(LawInput<Lanes>& in, int l, const LawInput<double>& one) {
  auto put = [l](Vec3T<Lanes>& to, const Vec3T<double>& v) {
    to.x[l] = v.x;
    to.y[l] = v.y;
    to.z[l] = v.z;
  };
  put(in.branch, one.branch);
  put(in.relative_velocity, one.relative_velocity);
  put(in.omega_i, one.omega_i);
  put(in.omega_j, one.omega_j);
  in.radius_i[l] = one.radius_i;
  in.radius_j[l] = one.radius_j;
  in.reduced_radius[l] = one.reduced_radius;
  in.reduced_mass[l] = one.reduced_mass;
  put(in.tangential_force, one.tangential_force);
  in.tangential_stiffness[l] = one.tangential_stiffness;
}

/// One step of the contact law: a pure function of the geometry, the time step
/// dt [s] and the previous history. Defined inline: it is the body of the hot
/// loop of the force pass (which runs the same template on lanes of contacts).
[[nodiscard, gnu::always_inline]] inline ContactResult hertz_mindlin(const HertzMindlinParams& law,
                                                                     const PairKinematics& k,
                                                                     const ContactHistory& previous,
                                                                     double dt) {
  ContactResult out;
  const double rsum = k.radius_i + k.radius_j;
  if (!touching(k.branch, rsum)) return out;  // not touching: history forgotten
  const LawOutput<double> r = hertz_mindlin_touching(law, law_input(k, previous), dt);
  out.touching = true;
  out.overlap = r.overlap;
  out.normal_elastic = r.normal_elastic;
  out.normal_total = r.normal_total;
  out.sliding = r.sliding;
  out.force_on_i = vec_of(r.force_on_i);
  out.torque_i = vec_of(r.torque_i);
  out.torque_j = vec_of(r.torque_j);
  out.history.tangential_force = vec_of(r.tangential_force);
  out.history.tangential_stiffness = r.tangential_stiffness;
  return out;
}

}  // namespace packwave
