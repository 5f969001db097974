// Static moduli from strain probes in the dynamic simulation (docs/physics.md
// section 7, last item; Agnolin & Roux, Phys. Rev. E 76, 061304, section III):
// an independent check of the stiffness-matrix moduli.
//
// From an equilibrium state, the cell (held fixed) is strained by +e and by -e
// along each of the six Voigt components, through a prescribed velocity
// gradient over `ramp_steps` steps (the tangential springs see the affine
// motion only through velocities, so a jump of the cell would miss it); the
// grains then relax at fixed cell until every net force is below
// `force_tolerance a^2 P` (torques `a^3 P`). Column k of the static stiffness
// is the central difference
//     C_:k = -(sigma(+e_k) - sigma(-e_k)) / (e_k(+) - e_k(-)),
// stresses positive in compression, strains positive in extension, the
// applied strain read back from the cell matrix. The central difference
// removes the second-order (Hertz) non-linearity; what remains differs from
// the stiffness-matrix C by the pre-stress terms of the Cauchy stress, of
// relative order P / C, and by the residual forces.
#pragma once

#include <string>

#include "dynamics/simulation.hpp"
#include "elasticity/elasticity_params.hpp"
#include "elasticity/stiffness.hpp"

namespace packwave {

struct StrainProbeResult {
  bool converged = false;         ///< every relaxation met the bound
  Mat6 stiffness = Mat6::Zero();  ///< static C [Pa]
  long steps = 0;                 ///< total steps of all relaxations
  double worst_force = 0.0;       ///< largest final |F| / (a^2 P) over the probes [-]
  /// With params.reversal, each probe's strain undone by the same ramp back and
  /// relaxed: the largest |sigma_back(+e) - sigma_back(-e)| / |sigma(+e) -
  /// sigma(-e)| over the six components (0 when elastic) [-]
  double irreversibility = 0.0;
  /// The one-sided C of each side against the relaxed start, column k =
  /// -(sigma(side) - sigma_0) / e(side): [0] the +e probes (the axial columns
  /// in extension), [1] the -e probes (in compression). Their mean is
  /// `stiffness` to second order. They differ where the law is not smooth at
  /// the state: a contact's F_T is scaled by K_T(new) / K_T(old) only where K_T
  /// decreases (contact/hertz_mindlin.hpp, step 2), a term of the extension
  /// side that the stiffness matrix, linear in the loading branch, does not
  /// have (docs/physics.md, "The tangential rescaling and the B excess") [Pa]
  Mat6 stiffness_sides[2] = {Mat6::Zero(), Mat6::Zero()};
  std::string message;
};

[[nodiscard]] StrainProbeResult strain_probe_moduli(const Simulation& state,
                                                    const StrainProbeParams& params = {});

/// Probes that say whether they measured a modulus. The linear range of a
/// granular packing is tiny (Agnolin & Roux 2007-III: strains of order the
/// contact deflection h/a times 1e-3 in poorly coordinated states, where
/// contacts open and slide), so a fixed amplitude is beyond it in some states
/// and wastefully small in others:
///   - the amplitude e is `strain` when given (> 0), else `strain_factor` times
///     the mean deflection <h>/a of the force-carrying contacts;
///   - the residual forces of a probe's relaxation make a stress error of about
///     force_tolerance P against a stress change of about C e: the bound of
///     each relaxation is probe.force_tolerance times its amplitude over
///     reference_strain (capped at probe.force_tolerance), so that the error
///     stays as small a part of the change at any amplitude;
///   - the probes run at e and at e / ratio; the response is linear when the
///     two C agree within `linearity` (the largest difference of a diagonal
///     entry over that entry) and the smaller, whose moduli are reported, is
///     elastic: each strain, undone by the same ramp back and relaxed, leaves
///     at most `reversibility` of its stress change
///     (StrainProbeResult::irreversibility). Agreement of two amplitudes
///     alone does not see a response that is irreversible at every amplitude:
///     contacts at the Coulomb bound slide, and a state whose pre-stress makes
///     its matrix indefinite (status no-geometric) snaps along its unstable
///     modes, at any strain. On the 1000-grain D state at 10 kPa the two
///     amplitudes agree to 0.5 % of C11 while 6 % of the stress change stays
///     when the strain is undone, and G is 6 % below the matrix's; on the
///     A state the stress comes back to 1e-5 and G agrees to 1e-4
///     (docs/physics.md, "Strain probes against the matrix");
///   - when the amplitude was scaled (not given) and the pair is not linear,
///     the amplitudes go down by `ratio` again, up to `refinements` times (one
///     more probe each: the smaller of a pair is the larger of the next), so
///     that the elastic range of a poorly coordinated state is found rather
///     than only said to be smaller: a 4000-grain D state at 10 kPa is not
///     linear at 1e-3 <h>/a (5.9e-8, the moduli of two amplitudes 3 % apart)
///     and is at 1.47e-8, within 0.31 % of the stiffness matrix
///     (docs/model_choices.md, "Strain probes");
///   - when linear, the moduli are those of the smaller amplitude of the pair
///     that agreed, `strain` its larger one and `elastic_range` that strain
///     when it is elastic too, else the smaller (the largest amplitude tested
///     that agreed and came back, a lower bound of the range);
///     when not, no modulus is reported and `elastic_range` is 0 (the range is
///     below the smallest `strain` tried, not resolved).

struct LinearProbeResult {
  bool converged = false;         ///< every relaxation of both amplitudes met its bound
  bool linear = false;            ///< the two amplitudes agree (see above)
  double strain = 0.0;            ///< e of the pair that decided (see above) [-]
  double first_strain = 0.0;      ///< the first amplitude tried [-]
  double mean_deflection = 0.0;   ///< <h>/a of the state [-]
  bool elastic = false;           ///< the smaller amplitude undone within params.reversibility (see above)
  double nonlinearity = 0.0;      ///< the largest relative difference of a diagonal entry of the two C [-]
  double irreversibility = 0.0;   ///< of the smaller amplitude (StrainProbeResult) [-]
  double asymmetry = 0.0;         ///< max |C_ij - C_ji| / sqrt(C_ii C_jj) of the smaller [-]
  double elastic_range = 0.0;     ///< see above [-]
  Mat6 stiffness = Mat6::Zero();  ///< C of e / ratio when linear, else zero [Pa]
  Mat6 stiffness_large = Mat6::Zero();  ///< C of e (whatever its linearity) [Pa]
  /// C of the smallest amplitude tried, whatever the verdict: what the probes
  /// measured, a modulus only when `linear` [Pa]
  Mat6 stiffness_last = Mat6::Zero();
  /// The one-sided C of that amplitude (StrainProbeResult::stiffness_sides) [Pa]
  Mat6 stiffness_sides[2] = {Mat6::Zero(), Mat6::Zero()};
  long steps = 0;
  std::string message;
};

[[nodiscard]] LinearProbeResult linear_probe_moduli(const Simulation& state,
                                                    const LinearProbeParams& params = {});

}  // namespace packwave
