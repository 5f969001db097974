#include "elasticity/strain_probe.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "dynamics/contact_view.hpp"

namespace packwave {

namespace {

/// Symmetric strain tensor of Voigt component k (engineering shears).
Mat3 voigt_tensor(int k, double e) {
  Mat3 m = Mat3::Zero();
  static constexpr int kRow[6] = {0, 1, 2, 1, 0, 0};
  static constexpr int kColumn[6] = {0, 1, 2, 2, 2, 1};
  if (k < 3) {
    m(kRow[k], kRow[k]) = e;
  } else {
    m(kRow[k], kColumn[k]) = m(kColumn[k], kRow[k]) = 0.5 * e;
  }
  return m;
}

Vec6 voigt_of(const Mat3& s) {
  Vec6 v;
  v << s(0, 0), s(1, 1), s(2, 2), s(1, 2), s(0, 2), s(0, 1);
  return v;
}

/// Largest |F| / (a^2 P) and |T| / (a^3 P) of the last force evaluation.
double worst_residual(const Simulation& sim, double a, double p) {
  double f = 0.0, t = 0.0;
  for (const Vec3& x : sim.grains().force) f = std::max(f, x.squaredNorm());
  for (const Vec3& x : sim.grains().torque) t = std::max(t, x.squaredNorm());
  return std::max(std::sqrt(f) / (a * a * p), std::sqrt(t) / (a * a * a * p));
}

/// Relax at fixed cell; returns steps taken, or -1 when the budget ran out.
long relax(Simulation& sim, const StrainProbeParams& params, double a, double p, double* worst) {
  long steps = 0;
  for (;;) {
    *worst = worst_residual(sim, a, p);
    if (*worst < params.force_tolerance) return steps;
    if (steps >= params.max_steps) return -1;
    const RunReport r = sim.run(params.check_interval);
    steps += r.steps;
    if (r.status == RunStatus::NumericalTrouble) return -1;
  }
}

}  // namespace

StrainProbeResult strain_probe_moduli(const Simulation& state, const StrainProbeParams& params) {
  StrainProbeResult out;
  Simulation base = state;
  const double a = base.material().diameter;
  const double p = std::abs(base.pressure());
  base.set_drive(CellDrive::fixed());
  if (params.friction >= 0.0 && params.friction != base.law().friction)
    base.set_friction(params.friction, true);
  if (params.global_damping >= 0.0) base.set_global_damping(params.global_damping);
  base.compute_forces();
  double worst = 0.0;
  long s = relax(base, params, a, p, &worst);
  if (s < 0) {
    out.message = fmt::format("the starting state did not relax below {:.1e} (reached {:.2e})",
                              params.force_tolerance, worst);
    out.worst_force = worst;
    return out;
  }
  out.steps += s;
  const Vec6 sigma0 = voigt_of(base.stress());
  const double dt = base.integration().time_step;
  for (int k = 0; k < 6; ++k) {
    Vec6 sigma[2], back[2];
    double applied[2];
    for (int side = 0; side < 2; ++side) {
      Simulation sim = base;
      const Mat3 h0 = sim.cell().matrix();
      const double e = side == 0 ? params.strain : -params.strain;
      CellDrive ramp = CellDrive::fixed();
      ramp.prescribed_rate = voigt_tensor(k, e) / (static_cast<double>(params.ramp_steps) * dt);
      sim.set_drive(ramp);
      sim.run(params.ramp_steps);
      sim.set_drive(CellDrive::fixed());
      // Applied strain, read back from the cell: sym(H H0^-1) - I.
      const Mat3 f = sim.cell().matrix() * h0.inverse();
      const Mat3 eps = 0.5 * (f + f.transpose()) - Mat3::Identity();
      applied[side] = k < 3 ? eps(k, k) : 2.0 * voigt_of(eps)(k);
      s = relax(sim, params, a, p, &worst);
      out.worst_force = std::max(out.worst_force, worst);
      if (s < 0) {
        out.message = fmt::format("probe {} ({}) did not relax below {:.1e} in {} steps (reached {:.2e})", k,
                                  side == 0 ? "+" : "-", params.force_tolerance, params.max_steps, worst);
        return out;
      }
      out.steps += s + params.ramp_steps;
      sigma[side] = voigt_of(sim.stress());
      if (params.reversal) {
        // The strain undone by the same ramp back: an elastic response returns
        // to the stress it started from; sliding contacts and snaps along
        // unstable modes leave part of the change behind.
        ramp.prescribed_rate = -ramp.prescribed_rate;
        sim.set_drive(ramp);
        sim.run(params.ramp_steps);
        sim.set_drive(CellDrive::fixed());
        s = relax(sim, params, a, p, &worst);
        out.worst_force = std::max(out.worst_force, worst);
        if (s < 0) {
          out.message =
              fmt::format("probe {} ({}) did not relax back below {:.1e} in {} steps (reached {:.2e})", k,
                          side == 0 ? "+" : "-", params.force_tolerance, params.max_steps, worst);
          return out;
        }
        out.steps += s + params.ramp_steps;
        back[side] = voigt_of(sim.stress());
      }
    }
    // What the strain left, odd in it as sliding and snaps are: a drift of the
    // state's own relaxation, the same after +e and -e, cancels.
    if (const double change = (sigma[0] - sigma[1]).norm(); params.reversal && change > 0.0)
      out.irreversibility = std::max(out.irreversibility, (back[0] - back[1]).norm() / change);
    out.stiffness.col(k) = -(sigma[0] - sigma[1]) / (applied[0] - applied[1]);
    for (int side = 0; side < 2; ++side)
      out.stiffness_sides[side].col(k) = -(sigma[side] - sigma0) / applied[side];
  }
  out.converged = true;
  return out;
}

LinearProbeResult linear_probe_moduli(const Simulation& state, const LinearProbeParams& params) {
  LinearProbeResult out;
  double hsum = 0.0;
  int n = 0;
  for (const ContactView& c : touching_contacts(state))
    if (c.carries_force()) {
      hsum += c.overlap;
      ++n;
    }
  out.mean_deflection = n > 0 ? hsum / n / state.material().diameter : 0.0;
  out.strain = params.probe.strain > 0.0 ? params.probe.strain : params.strain_factor * out.mean_deflection;
  if (!(out.strain > 0.0)) {
    out.message = "no force-carrying contact: no amplitude to scale the probes to";
    return out;
  }
  out.first_strain = out.strain;
  const int pairs = 1 + (params.probe.strain > 0.0 ? 0 : std::max(0, params.refinements));
  StrainProbeResult large = strain_probe_moduli(state, params.at(out.strain));
  out.steps = large.steps;
  for (int pair = 0; pair < pairs; ++pair) {
    if (pair > 0) out.strain /= params.ratio;
    const StrainProbeResult small = large.converged
                                        ? strain_probe_moduli(state, params.at(out.strain / params.ratio))
                                        : StrainProbeResult{};
    out.steps += small.steps;
    out.converged = large.converged && small.converged;
    if (!out.converged) {
      out.message = large.converged ? small.message : large.message;
      return out;
    }
    if (pair == 0) out.stiffness_large = large.stiffness;
    out.stiffness_last = small.stiffness;
    for (int side = 0; side < 2; ++side) out.stiffness_sides[side] = small.stiffness_sides[side];
    // Each diagonal entry against its own value: a shear entry three times
    // smaller than the compressions' is held to the same relative accuracy.
    out.nonlinearity = 0.0;
    for (int k = 0; k < 6; ++k) {
      const double c = std::abs(small.stiffness(k, k));
      out.nonlinearity = std::max(
          out.nonlinearity, c > 0.0 ? std::abs(large.stiffness(k, k) - small.stiffness(k, k)) / c : 1.0);
    }
    out.irreversibility = small.irreversibility;
    out.asymmetry = 0.0;
    for (int i = 0; i < 6; ++i)
      for (int j = i + 1; j < 6; ++j)
        out.asymmetry =
            std::max(out.asymmetry, std::abs(small.stiffness(i, j) - small.stiffness(j, i)) /
                                        std::sqrt(std::abs(small.stiffness(i, i) * small.stiffness(j, j))));
    // The moduli are the smaller amplitude's: it must be elastic, and the
    // larger agree with it; the range reaches the larger only if it is elastic too.
    out.elastic = !params.probe.reversal || small.irreversibility <= params.reversibility;
    out.linear = out.nonlinearity <= params.linearity && out.elastic;
    const bool large_elastic = !params.probe.reversal || large.irreversibility <= params.reversibility;
    if (out.linear) {
      out.stiffness = small.stiffness;
      out.elastic_range = large_elastic ? out.strain : out.strain / params.ratio;
      if (pair > 0)
        out.message =
            fmt::format("linear at {:.3g} (not at {:.3g}): the elastic range of this state is small",
                        out.strain, out.first_strain);
      return out;
    }
    large = small;
  }
  if (!out.elastic)
    out.message = fmt::format(
        "the response is not elastic: undone, the strain {:.3g} leaves {:.2g} of its stress change (bound "
        "{:.2g}; the moduli at {:.3g} and {:.3g} differ by {:.2g}): contacts slide or the packing rearranges "
        "at every amplitude tried, down to {:.3g}; the stiffness matrix holds every contact stuck and "
        "rearranges nothing, an upper bound of this state's static moduli",
        out.strain / params.ratio, out.irreversibility, params.reversibility, out.strain,
        out.strain / params.ratio, out.nonlinearity, out.strain / params.ratio);
  else
    out.message = fmt::format(
        "the response is not linear: the moduli at strains {:.3g} and {:.3g} differ by {:.2g} (bound "
        "{:.2g}); the elastic range of this state is below {:.3g}",
        out.strain, out.strain / params.ratio, out.nonlinearity, params.linearity, out.strain);
  return out;
}

}  // namespace packwave
