#include "protocols/pressure_path.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace packwave {

std::vector<double> paper_pressures() {
  std::vector<double> p;
  for (int k = 0; k <= 8; ++k) p.push_back(1e4 * std::pow(10.0, 0.5 * k));
  return p;
}

CellDrive loading_drive(Loading loading, int axis, double target) {
  if (loading == Loading::Isotropic) return CellDrive::isotropic_pressure(target);
  CellDrive d;  // strain control at rate 0 on every axis, then the stress axes
  for (int a = 0; a < 3; ++a) {
    const bool stress_axis = loading == Loading::Oedometric ? a == axis : a != axis;
    if (!stress_axis) continue;
    d.mode[a] = AxisControl::Stress;
    d.target_stress[a] = target;
  }
  return d;
}

Vec3 cell_lengths(const PeriodicCell& cell) {
  const Mat3& h = cell.matrix();
  return {h.col(0).norm(), h.col(1).norm(), h.col(2).norm()};
}

std::vector<PathPoint> path_points(const std::vector<double>& pressures, bool cycle) {
  std::vector<PathPoint> out;
  out.reserve(2 * pressures.size());
  for (double p : pressures) out.push_back({static_cast<int>(out.size()), p, false});
  if (cycle)
    for (size_t k = pressures.size(); k-- > 1;)
      out.push_back({static_cast<int>(out.size()), pressures[k - 1], true});
  return out;
}

std::vector<PathPoint> triaxial_points(double pressure, double axial_strain, int steps) {
  std::vector<PathPoint> out;
  out.reserve(static_cast<size_t>(steps) + 1);
  for (int k = 0; k <= steps; ++k)
    out.push_back({k, pressure, false, k == steps ? axial_strain : axial_strain * k / steps});
  return out;
}

std::vector<PathPoint> loading_points(Loading loading, const std::vector<double>& pressures, bool cycle,
                                      double axial_strain, int strain_steps) {
  if (loading == Loading::Triaxial) return triaxial_points(pressures.front(), axial_strain, strain_steps);
  return path_points(pressures.empty() ? paper_pressures() : pressures, cycle);
}

bool rectangular(const PeriodicCell& cell) {
  const Mat3& h = cell.matrix();
  return (h - Mat3(h.diagonal().asDiagonal())).cwiseAbs().maxCoeff() <=
         1e-12 * h.diagonal().cwiseAbs().maxCoeff();
}

namespace {

/// One strain step of a triaxial test (docs/physics.md, section 10): the axial
/// length taken from where it is to `target_length` [m] at the step's strain
/// rate (by default 1e-4 in inertia number at the lateral pressure: with the
/// cell law's cap, 1e-3, a loose D sample at 100 kPa mobilises half the q/p it
/// shows at 1e-4 and 1e-5, which agree within 3 %), in n steps of the
/// same rate so that (1 + L dt)^n lands on the target (the cell update of
/// simulation.hpp, H <- (I + dt L) H); then held fixed, the lateral stresses
/// at P, until the equilibrium criterion holds.
CompressionOutcome strain_step(Simulation& sim, int axis, double target_length, const StepSettings& st,
                               const CompressionProgress& progress) {
  CellDrive drive = loading_drive(Loading::Triaxial, axis, st.compression.pressure);
  sim.set_control({drive, st.compression.cell_law});
  const double ratio = target_length / sim.cell().matrix()(axis, axis);
  const double dt = sim.integration().time_step;
  const double rate =
      st.strain_rate > 0.0 ? st.strain_rate : cell_law_scales(sim.control(), sim.material()).rate_cap;
  const long n = std::max(1L, static_cast<long>(std::ceil(std::abs(std::log(ratio)) / (rate * dt))));
  drive.prescribed_rate(axis, axis) = (std::pow(ratio, 1.0 / double(n)) - 1.0) / dt;
  sim.set_drive(drive);
  const RunReport straining = sim.run(n);
  CompressionOutcome out;
  if (straining.status == RunStatus::NumericalTrouble) {
    out.status = straining.status;
    out.message = straining.message;
    out.steps = straining.steps;
    out.residuals = equilibrium_residuals(sim, st.compression.pressure);
    return out;
  }
  drive.prescribed_rate(axis, axis) = 0.0;
  CompressionParams cp = st.compression;
  cp.drive = drive;
  out = compress_to_equilibrium(sim, cp, progress);
  out.steps += straining.steps;
  return out;
}

}  // namespace

bool follow_pressure_path(Simulation& sim, Loading loading, int axis, const std::vector<PathPoint>& points,
                          size_t first, Vec3& reference_lengths,
                          const std::function<StepSettings(double)>& settings,
                          const std::function<bool(const Simulation&, const PathResult&)>& done,
                          const CompressionProgress& progress) {
  for (size_t k = first; k < points.size(); ++k) {
    const StepSettings st = settings(points[k].pressure);
    sim.set_time_step(st.time_step);
    sim.set_free_grain_damping(st.free_grain_damping);
    sim.set_global_damping(st.global_damping);
    const auto t0 = std::chrono::steady_clock::now();
    PathResult r;
    r.point = points[k];
    const bool straining = loading == Loading::Triaxial && points[k].axial_strain > 0.0;
    if (straining) {
      r.outcome =
          strain_step(sim, axis, reference_lengths[axis] * (1.0 - points[k].axial_strain), st, progress);
    } else {
      CompressionParams cp = st.compression;
      // A triaxial test's step 0 is the isotropic consolidation at P.
      if (loading == Loading::Oedometric) cp.drive = loading_drive(loading, axis, points[k].pressure);
      r.outcome = compress_to_equilibrium(sim, cp, progress);
      if (loading == Loading::Triaxial) reference_lengths = cell_lengths(sim.cell());
    }
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.stats = packing_stats(sim);
    if (!done(sim, r)) return false;
    if (!r.outcome.equilibrium) return false;
  }
  return true;
}

}  // namespace packwave
