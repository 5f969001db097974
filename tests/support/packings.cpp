#include "support/packings.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "protocols/granular_gas.hpp"
#include "session/setup.hpp"

namespace packwave::test {

Material glass(double diameter) {
  Material m;
  m.diameter = diameter;
  return m;
}

HertzMindlinParams law_of(const Material& m, double mu, double zeta) {
  HertzMindlinParams law;
  law.plane_strain_modulus = m.plane_strain_modulus();
  law.poisson_ratio = m.poisson_ratio;
  law.friction = mu;
  law.damping_ratio = zeta;
  return law;
}

Simulation fcc_lattice(const Material& m, const HertzMindlinParams& law, int cells, double overlap, double dt,
                       int threads) {
  const double d = m.diameter - overlap;  // nearest-neighbour distance
  const double c = d * std::sqrt(2.0);    // cubic lattice constant
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::vector<Vec3> s;
  for (int x = 0; x < cells; ++x)
    for (int y = 0; y < cells; ++y)
      for (int z = 0; z < cells; ++z)
        for (const Vec3& b : basis) s.push_back((Vec3(x, y, z) + b) / double(cells));
  std::vector<double> radii(s.size(), 0.5 * m.diameter);
  IntegrationParams ip;
  ip.time_step = dt;
  ip.skin = 0.05 * m.diameter;
  return Simulation(m, law, PeriodicCell::cubic(c * cells), Grains::make(m, radii, s), ip, CellControl{},
                    threads);
}

Simulation dense_random(const Material& m, const HertzMindlinParams& law, Index n, double phi,
                        std::uint64_t seed, double v, double w, const Mat3& shape, int threads,
                        double polydispersity) {
  GasParams gp;
  gp.grains = n;
  gp.seed = seed;
  gp.polydispersity = polydispersity;
  GranularGas gas = make_granular_gas(m, gp);
  const double scale = std::cbrt(0.45 / phi);
  const Mat3 h = gas.cell.matrix() * scale * shape / std::cbrt(shape.determinant());
  Grains g = Grains::make(m, gas.radii, gas.reduced);
  for (Index k = 0; k < n; ++k)
    for (int a = 0; a < 3; ++a) {
      g.velocity[k][a] = v * random_normal(seed, RngStream::Test, a, k);
      g.omega[k][a] = w * random_normal(seed, RngStream::Test, 3 + a, k);
    }
  IntegrationParams ip;
  ip.time_step = 2e-9;
  ip.skin = 0.1 * m.diameter;
  return Simulation(m, law, PeriodicCell(h), std::move(g), ip, CellControl{}, threads);
}

Simulation prepared_sample(Protocol protocol, Index grains, long seed) {
  Config cfg;
  cfg.preparation.grains = grains;
  cfg.preparation.seed = seed;
  const PreparationPlan plan = preparation_plan(cfg, protocol);
  Simulation sim = make_gas_simulation(cfg, assembly_friction(plan));
  EXPECT_TRUE(prepare_packing(sim, plan).equilibrium);
  return sim;
}

Mat3 sheared_shape() {
  Mat3 h;
  h << 1.0, 0.3, 0.1, 0.0, 1.1, -0.2, 0.0, 0.0, 0.9;
  return h;
}

}  // namespace packwave::test
