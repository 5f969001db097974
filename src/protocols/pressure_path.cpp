#include "protocols/pressure_path.hpp"

#include <chrono>
#include <cmath>

namespace packwave {

std::vector<double> paper_pressures() {
  std::vector<double> p;
  for (int k = 0; k <= 8; ++k) p.push_back(1e4 * std::pow(10.0, 0.5 * k));
  return p;
}

const char* loading_name(Loading l) { return l == Loading::Oedometric ? "oedometric" : "isotropic"; }

CellDrive loading_drive(Loading loading, int axis, double target) {
  if (loading == Loading::Isotropic) return CellDrive::isotropic_pressure(target);
  CellDrive d;  // strain control at rate 0 on every axis: the lateral lengths fixed
  d.mode[axis] = AxisControl::Stress;
  d.target_stress[axis] = target;
  return d;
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

bool follow_pressure_path(Simulation& sim, Loading loading, int axis, const std::vector<PathPoint>& points,
                          size_t first, const std::function<StepSettings(double)>& settings,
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
    CompressionParams cp = st.compression;
    if (loading != Loading::Isotropic) cp.drive = loading_drive(loading, axis, points[k].pressure);
    r.outcome = compress_to_equilibrium(sim, cp, progress);
    r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.stats = packing_stats(sim);
    if (!done(sim, r)) return false;
    if (!r.outcome.equilibrium) return false;
  }
  return true;
}

}  // namespace packwave
