#include "protocols/granular_gas.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/errors.hpp"
#include "core/rng.hpp"
#include "geometry/neighbor_list.hpp"
#include "geometry/space_filling.hpp"

namespace packwave {

namespace {

/// Renumber the grains along a Morton curve of cells about one diameter wide,
/// so that grains close in space are close in memory (the force pass and the
/// gather then work in cache). Grains move little in a dense packing, so the
/// order stays good for the whole run.
void sort_along_morton_curve(GranularGas& gas) {
  const size_t n = gas.reduced.size();
  double r_mean = 0.0;
  for (double r : gas.radii) r_mean += r / double(n);
  const std::vector<Index> order = morton_order(gas.cell, gas.reduced, 2.0 * r_mean);
  std::vector<Vec3> s(n);
  std::vector<double> r(n);
  for (size_t k = 0; k < n; ++k) {
    s[k] = gas.reduced[static_cast<size_t>(order[k])];
    r[k] = gas.radii[static_cast<size_t>(order[k])];
  }
  gas.reduced = std::move(s);
  gas.radii = std::move(r);
}

}  // namespace

GranularGas make_granular_gas(const Material& material, const GasParams& params) {
  if (params.grains < 2) throw InputError("granular gas: need at least 2 grains");
  if (!(params.solid_fraction > 0.0 && params.solid_fraction <= 0.55))
    throw InputError("granular gas: solid fraction must be in (0, 0.55], got " +
                     std::to_string(params.solid_fraction));
  if (!(params.polydispersity >= 0.0 && params.polydispersity < 1.0))
    throw InputError("granular gas: polydispersity must be in [0, 1)");

  GranularGas gas;
  const auto n = static_cast<size_t>(params.grains);
  gas.radii.resize(n);
  double solid = 0.0;
  for (size_t k = 0; k < n; ++k) {
    const double u = random_uniform(params.seed, RngStream::GasRadii, 0, k);
    gas.radii[k] = 0.5 * material.diameter * (1.0 + params.polydispersity * (2.0 * u - 1.0));
    solid += sphere_volume(gas.radii[k]);
  }
  const double edge = std::cbrt(solid / params.solid_fraction);
  if (params.aspect.minCoeff() <= 0.0 || !params.aspect.allFinite())
    throw InputError("granular gas: the aspect of the cell must be three positive numbers");
  const Vec3 lengths = edge * params.aspect / std::cbrt(params.aspect.prod());
  gas.cell = PeriodicCell(Mat3(lengths.asDiagonal()));
  gas.reduced.resize(n);
  for (size_t k = 0; k < n; ++k)
    for (int a = 0; a < 3; ++a)
      gas.reduced[k][a] = random_uniform(params.seed, RngStream::GasPositions, a, k);

  // Jacobi relaxation of the overlaps (see header).
  constexpr double kMargin = 1e-3;  // target gap of a push, relative to R_i + R_j
  const double skin = 0.3 * material.diameter;
  const Mat3& h = gas.cell.matrix();
  const Mat3& hinv = gas.cell.inverse();
  NeighborList list;
  std::vector<Vec3> push(n);
  for (int sweep = 0; sweep < params.max_sweeps; ++sweep) {
    if (list.needs_rebuild(gas.cell, gas.reduced)) list.build(gas.cell, gas.reduced, gas.radii, skin);
    for (auto& p : push) p.setZero();
    bool any = false;
    for (const auto& p : list.pairs()) {
      const Vec3 r = h * (gas.reduced[p.j] + p.shift.as_vec() - gas.reduced[p.i]);
      const double target = (gas.radii[p.i] + gas.radii[p.j]) * (1.0 + kMargin);
      const double d = r.norm();
      if (d >= target) continue;
      if (d < gas.radii[p.i] + gas.radii[p.j]) any = true;  // a true overlap remains
      const Vec3 nrm = d > 0.0 ? Vec3(r / d) : Vec3::UnitX();
      const Vec3 move = 0.5 * (target - d) * nrm;
      push[p.i] -= move;
      push[p.j] += move;
    }
    if (!any) {
      gas.sweeps = sweep;
      for (auto& s : gas.reduced)
        for (int a = 0; a < 3; ++a) wrap_unit(s[a]);
      sort_along_morton_curve(gas);
      return gas;
    }
    for (size_t k = 0; k < n; ++k) gas.reduced[k] += hinv * push[k];
  }
  throw InputError("granular gas: could not remove the overlaps in " + std::to_string(params.max_sweeps) +
                   " sweeps; lower preparation.initial_solid_fraction");
}

}  // namespace packwave
