#include "protocols/enthalpy_minimiser.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "dynamics/contact_view.hpp"

namespace packwave {

double enthalpy(const Simulation& sim, double pressure) {
  return elastic_energy(sim) + pressure * sim.cell().volume();
}

namespace {

/// The residuals of the criterion (dynamics/equilibrium.hpp) with every axis
/// held at P, as the minimiser holds them; no kinetic energy (at rest).
EquilibriumResiduals static_residuals(const Simulation& sim, double pressure) {
  EquilibriumResiduals r = grain_residuals(sim, pressure);
  for (int ax = 0; ax < 3; ++ax)
    r.stress = std::max(r.stress, std::abs(sim.stress()(ax, ax) - pressure) / pressure);
  return r;
}

/// q += h dq on the generalised coordinates of the header, as both minimisers
/// move: the cell stretched by exp(h du_a / c) first (the grains follow it
/// affinely), then grain k displaced by h dx(k) in Cartesian space.
template <class Displacement>
void advance(Simulation& sim, double h, const Vec3& du, double c, Displacement dx) {
  Mat3 stretch = Mat3::Identity();
  for (int ax = 0; ax < 3; ++ax) stretch(ax, ax) = std::exp(h * du[ax] / c);
  sim.set_cell_matrix(stretch * sim.cell().matrix());
  const Mat3 hinv = sim.cell().inverse();
  Grains& g = sim.mutable_grains();
  for (Index k = 0; k < g.size(); ++k) g.reduced[k] += hinv * (h * dx(k));
}

/// The stops both minimisers share, on the state's residuals (out.residuals,
/// computed): non-finite forces or stress, every residual within the margin,
/// the budget spent. Sets the status and message; true when it must stop.
bool reached_a_stop(const Simulation& sim, const EquilibriumTolerances& tolerances,
                    const MinimiserParams& params, MinimiserOutcome& out) {
  if (!sim.stress().allFinite() || !std::isfinite(out.residuals.force)) {
    out.status = MinimiserStatus::NumericalTrouble;
    out.message = fmt::format("non-finite forces or stress after {} evaluations", out.evaluations);
    return true;
  }
  if (out.residuals.force < params.margin * tolerances.force &&
      out.residuals.torque < params.margin * tolerances.torque &&
      out.residuals.stress < params.margin * tolerances.stress) {
    out.status = MinimiserStatus::Converged;
    return true;
  }
  if (out.evaluations >= params.max_evaluations) {
    out.status = MinimiserStatus::Budget;
    out.message = fmt::format("no minimum within {} force evaluations", params.max_evaluations);
    return true;
  }
  return false;
}

/// L-BFGS (Nocedal & Wright, Numerical Optimization, 2nd ed. 2006, algorithm
/// 7.4, the two-loop recursion, within algorithm 7.5) on the generalised
/// coordinates of the header: q = (the grains' Cartesian displacements, the
/// cell's stretches u_a), the gradient g = (-F_k, -V (sigma_aa - P) / c).
/// The step is cut so that no grain (nor a cell edge) moves farther than the
/// dynamics' blow-up guard, then halved until the Armijo condition holds on
/// the change of H, which is taken by the trapezoidal rule on the slope
/// g . d at both ends (exact for a quadratic H). No energy is computed: at
/// 10 kPa the elastic energy is below 1e-4 of P V, and H itself would lose
/// the change of a converging step to rounding.
MinimiserOutcome minimise_lbfgs(Simulation& sim, double pressure, const EquilibriumTolerances& tolerances,
                                const MinimiserParams& params, const MinimiserProgress& progress,
                                long report_interval, MinimiserOutcome out) {
  using Vector = Eigen::VectorXd;
  const Index n = sim.grains().size();
  const Eigen::Index dim = 3 * n + 3;
  const double a = sim.material().diameter;
  const double c = params.cell_factor * std::sqrt(sim.cell().volume() / a);
  const double r_min = *std::min_element(sim.grains().radius.begin(), sim.grains().radius.end());
  const double max_move = sim.integration().max_step_displacement * r_min;
  const int memory = static_cast<int>(params.lbfgs_memory);
  constexpr double kArmijo = 1e-4;  // c_1 of the sufficient decrease (Nocedal & Wright, 3.4)
  constexpr int kHalvings = 20;     // of a step before the line search gives up

  auto gradient = [&](Vector& g) {
    const std::vector<Vec3>& f = sim.grains().force;
    for (Index k = 0; k < n; ++k) g.segment<3>(3 * k) = -f[k];
    const double vol = sim.cell().volume();
    for (int ax = 0; ax < 3; ++ax) g[3 * n + ax] = -vol * (sim.stress()(ax, ax) - pressure) / c;
  };
  std::vector<Vec3> reduced0;
  Mat3 cell0;
  // q = q0 + alpha d from the saved state.
  auto place = [&](double alpha, const Vector& d) {
    sim.set_cell_matrix(cell0);
    sim.mutable_grains().reduced = reduced0;
    advance(sim, alpha, Vec3(d.tail<3>()), c, [&](Index k) { return Vec3(d.segment<3>(3 * k)); });
    sim.evaluate_forces();
    ++out.evaluations;
  };

  // The last `memory` pairs (s, y) in a ring: pair i of `count` is at (first + i) % memory.
  std::vector<Vector> s_hist(static_cast<size_t>(memory), Vector(dim)), y_hist = s_hist;
  std::vector<double> rho(static_cast<size_t>(memory)), alpha_i(static_cast<size_t>(memory));
  int first = 0, count = 0;
  Vector g(dim), g_new(dim), d(dim);
  gradient(g);
  long failures = 0;
  long next_report = report_interval;
  while (true) {
    out.residuals = static_residuals(sim, pressure);
    if (reached_a_stop(sim, tolerances, params, out)) break;
    if (progress && report_interval > 0 && out.evaluations >= next_report) {
      next_report = (out.evaluations / report_interval + 1) * report_interval;
      if (!progress(sim, out.evaluations, out.residuals)) {
        out.status = MinimiserStatus::Stopped;
        break;
      }
    }
    // d = -H g by the two-loop recursion, H_0 = (s.y / y.y) I from the last pair.
    d = -g;
    for (int i = count - 1; i >= 0; --i) {
      const size_t j = static_cast<size_t>((first + i) % memory);
      alpha_i[j] = rho[j] * s_hist[j].dot(d);
      d -= alpha_i[j] * y_hist[j];
    }
    if (count > 0) {
      const size_t last = static_cast<size_t>((first + count - 1) % memory);
      d *= s_hist[last].dot(y_hist[last]) / y_hist[last].squaredNorm();
    }
    for (int i = 0; i < count; ++i) {
      const size_t j = static_cast<size_t>((first + i) % memory);
      d += (alpha_i[j] - rho[j] * y_hist[j].dot(d)) * s_hist[j];
    }
    double slope = g.dot(d);
    if (!(slope < 0.0)) {  // not downhill: steepest descent, the memory cleared
      count = 0;
      d = -g;
      slope = -g.squaredNorm();
    }
    // The largest grain move, one square root for all (sqrt is monotonic and
    // correctly rounded: the root of the largest square is the largest root).
    double largest2 = 0.0;
    for (Index k = 0; k < n; ++k) largest2 = std::max(largest2, d.segment<3>(3 * k).squaredNorm());
    double largest = std::sqrt(largest2);
    for (int ax = 0; ax < 3; ++ax)
      largest = std::max(largest, std::abs(d[3 * n + ax]) * sim.cell().matrix().col(ax).norm() / c);
    double alpha = largest > max_move ? max_move / largest : 1.0;
    ++out.iterations;
    if (largest > max_move) ++out.capped;
    // Without curvature pairs (the start, a restart) the steepest-descent step
    // has no scale: at most a hundredth of the guard.
    if (count == 0 && largest > 0.0) alpha = std::min(alpha, 0.01 * max_move / largest);
    reduced0 = sim.grains().reduced;
    cell0 = sim.cell().matrix();
    bool accepted = false;
    for (int trial = 0; trial < kHalvings && !accepted; ++trial) {
      place(alpha, d);
      gradient(g_new);
      accepted = 0.5 * alpha * (slope + g_new.dot(d)) <= kArmijo * alpha * slope;
      if (!accepted) alpha *= 0.5;
    }
    if (!accepted) {  // the last (smallest) step is kept; the memory restarts
      ++out.restarts;
      count = 0;
      if (++failures > params.uphill_limit) {
        out.status = MinimiserStatus::Uphill;
        out.message = fmt::format("{} line searches in a row found no descent", failures);
        break;
      }
    } else {
      failures = 0;
      // The new pair, kept when its curvature s.y is positive (the update
      // then stays positive definite, Nocedal & Wright 6.7).
      const size_t j = static_cast<size_t>(count < memory ? (first + count) % memory : first);
      s_hist[j] = alpha * d;
      y_hist[j] = g_new - g;
      const double sy = s_hist[j].dot(y_hist[j]);
      if (sy > 1e-12 * s_hist[j].norm() * y_hist[j].norm()) {
        rho[j] = 1.0 / sy;
        if (count < memory)
          ++count;
        else
          first = (first + 1) % memory;
      }
    }
    g.swap(g_new);
  }
  sim.come_to_rest();
  out.enthalpy_end = enthalpy(sim, pressure);
  return out;
}

}  // namespace

MinimiserOutcome minimise_enthalpy(Simulation& sim, double pressure, const EquilibriumTolerances& tolerances,
                                   const MinimiserParams& params, const MinimiserProgress& progress,
                                   long report_interval) {
  if (sim.law().friction != 0.0)
    throw std::invalid_argument(
        fmt::format("the enthalpy minimiser needs a frictionless law (mu = {} here)", sim.law().friction));
  MinimiserOutcome out;
  out.method = params.method;
  sim.come_to_rest();
  sim.evaluate_forces();
  out.evaluations = 1;
  out.enthalpy_start = enthalpy(sim, pressure);
  if (params.method == MinimiserMethod::Lbfgs)
    return minimise_lbfgs(sim, pressure, tolerances, params, progress, report_interval, out);

  const Index n = sim.grains().size();
  const double a = sim.material().diameter;
  const double mass = sim.grains().total_mass() / static_cast<double>(std::max<Index>(n, 1));
  const double dt_md = sim.integration().time_step;
  const double dt_max = params.max_step * dt_md;
  const double dt_min = params.min_step * dt_md;
  const double c = params.cell_factor * std::sqrt(sim.cell().volume() / a);
  const double r_min = *std::min_element(sim.grains().radius.begin(), sim.grains().radius.end());
  // The largest move of one step (FIRE's "maxmove"): the blow-up guard of the dynamics.
  const double max_move = sim.integration().max_step_displacement * r_min;
  double dt = dt_md;
  double alpha = params.mixing_start;
  long downhill = 0, uphill = 0;
  std::vector<Vec3> v(static_cast<size_t>(n), Vec3::Zero());
  Vec3 w = Vec3::Zero();  // the cell's stretch velocities du_a/dt

  // The generalised force on u_a: -dH/du_a = V (sigma_aa - P) / c.
  auto cell_force = [&] {
    const double vol = sim.cell().volume();
    Vec3 gf;
    for (int ax = 0; ax < 3; ++ax) gf[ax] = vol * (sim.stress()(ax, ax) - pressure) / c;
    return gf;
  };
  // x_k += h v_k, u += h w.
  auto move = [&](double h) { advance(sim, h, w, c, [&](Index k) { return v[k]; }); };

  long iteration = 0;
  bool cell_free = !params.fixed_cell_first;
  while (true) {
    out.residuals = static_residuals(sim, pressure);
    if (!cell_free && out.residuals.force < params.margin * tolerances.force) {
      cell_free = true;  // the grains at rest in the fixed cell: now the cell with them
      iteration = 0;
      downhill = 0;
      dt = dt_md;
      alpha = params.mixing_start;
    }
    if (reached_a_stop(sim, tolerances, params, out)) break;
    if (progress && report_interval > 0 && out.evaluations % report_interval == 0 &&
        !progress(sim, out.evaluations, out.residuals)) {
      out.status = MinimiserStatus::Stopped;
      break;
    }
    const std::vector<Vec3>& f = sim.grains().force;
    const Vec3 gf = cell_free ? cell_force() : Vec3::Zero();
    double power = gf.dot(w);
    for (Index k = 0; k < n; ++k) power += f[k].dot(v[k]);
    if (power > 0.0) {
      ++downhill;
      uphill = 0;
      if (downhill > params.delay) {
        dt = std::min(dt * params.step_growth, dt_max);
        alpha *= params.mixing_decay;
      }
    } else {
      downhill = 0;
      ++out.restarts;
      if (++uphill > params.uphill_limit) {
        out.status = MinimiserStatus::Uphill;
        out.message = fmt::format("{} uphill steps in a row", uphill - 1);
        break;
      }
      if (iteration >= params.delay) {  // FIRE 2.0's initial delay
        dt = std::max(dt * params.step_shrink, dt_min);
        alpha = params.mixing_start;
      }
      move(-0.5 * dt);  // back by half a step: the power turned negative in between
      std::fill(v.begin(), v.end(), Vec3::Zero());
      w.setZero();
    }
    // Semi-implicit Euler with the mixing of the velocity towards the force.
    double v2 = 0.0, f2 = gf.squaredNorm();
    w += (dt / mass) * gf;
    v2 += w.squaredNorm();
    for (Index k = 0; k < n; ++k) {
      v[k] += (dt / mass) * f[k];
      v2 += v[k].squaredNorm();
      f2 += f[k].squaredNorm();
    }
    // (f2 = 0 only at a converged state, which the loop has left already.)
    const double keep = f2 > 0.0 ? 1.0 - alpha : 1.0;
    const double mix = f2 > 0.0 ? alpha * std::sqrt(v2 / f2) : 0.0;
    w = keep * w + mix * gf;
    double largest2 = 0.0;  // and the largest speed, for the cap below
    for (Index k = 0; k < n; ++k) {
      v[k] = keep * v[k] + mix * f[k];
      largest2 = std::max(largest2, v[k].squaredNorm());
    }
    // No grain (nor a cell edge) moves farther than max_move in one step.
    const Vec3 lengths(sim.cell().matrix().col(0).norm(), sim.cell().matrix().col(1).norm(),
                       sim.cell().matrix().col(2).norm());
    double largest = dt * std::sqrt(largest2);
    for (int ax = 0; ax < 3; ++ax) largest = std::max(largest, dt * std::abs(w[ax]) * lengths[ax] / c);
    if (largest > max_move) {
      const double scale = max_move / largest;
      w *= scale;
      for (Vec3& x : v) x *= scale;
    }
    move(dt);
    sim.evaluate_forces();
    ++out.evaluations;
    ++iteration;
    ++out.iterations;
  }
  sim.come_to_rest();
  out.enthalpy_end = enthalpy(sim, pressure);
  out.last_step = dt / dt_md;
  return out;
}

}  // namespace packwave
