// Two-grain Hertz collision in a large periodic cell (docs/physics.md, section 2).
//
// Elastic (zeta = 0) head-on impact at relative speed v0, reduced mass m*,
// F = k h^(3/2) with k = (2/3) E~ sqrt(R*): energy conservation gives the
// maximum overlap h_max = (5 m* v0^2 / (4 k))^(2/5), the peak force k h_max^(3/2),
// and the duration t_c = 2 (h_max / v0) int_0^1 dx / sqrt(1 - x^(5/2))
// (Johnson, Contact Mechanics, 1985, s.11.4); the integral is evaluated here by
// quadrature, independently of the simulation.
// Damped impacts: the restitution coefficient of the law is independent of v0
// (the damping alpha_N = 2 zeta sqrt(m* K_N) scales like the Hertz force), and
// equals that of the same 1-D equation of motion integrated by RK4 at a 20x
// finer step (the independent computation).
#include <gtest/gtest.h>

#include <cmath>

#include "support/packings.hpp"

// This file's names in a namespace of its own: the test executables are
// unity builds of several files (tests/CMakeLists.txt).
namespace packwave_test_hertz_impact {
using namespace packwave;

namespace {

const Material kGlass = test::glass();
const double kA = kGlass.diameter;
const double kM = kGlass.sphere_mass(0.5 * kA);
const double kMStar = 0.5 * kM;
const double kK = (2.0 / 3.0) * kGlass.plane_strain_modulus() * std::sqrt(0.25 * kA);

double duration_integral() {
  // x = 1 - t^2 removes the endpoint singularity: int_0^1 2t / sqrt(1 - (1 - t^2)^(5/2)) dt.
  auto f = [](double t) {
    if (t == 0.0) return 2.0 / std::sqrt(2.5);  // limit t -> 0
    return 2.0 * t / std::sqrt(1.0 - std::pow(1.0 - t * t, 2.5));
  };
  const int n = 20000;  // Simpson, smooth integrand: error << 1e-9
  double s = f(0.0) + f(1.0);
  for (int k = 1; k < n; ++k) s += (k % 2 ? 4.0 : 2.0) * f(double(k) / n);
  return s / (3.0 * n);
}

struct Impact {
  double duration = 0.0;
  double peak_force = 0.0;
  double restitution = 0.0;
};

Impact simulate(double v0, double zeta, double dt) {
  const double edge = 10 * kA;
  const double s0 = 0.5 * kA / edge;
  std::vector<double> radii(2, 0.5 * kA);
  std::vector<Vec3> s = {Vec3(0.5 - s0, 0.5, 0.5), Vec3(0.5 + s0, 0.5, 0.5)};
  Grains g = Grains::make(kGlass, radii, s);
  g.velocity[0] = Vec3(0.5 * v0, 0, 0);
  g.velocity[1] = Vec3(-0.5 * v0, 0, 0);
  IntegrationParams ip;
  ip.time_step = dt;
  ip.skin = 0.1 * kA;
  Simulation sim(kGlass, test::law_of(kGlass, 0.0, zeta), PeriodicCell::cubic(edge), std::move(g), ip,
                 CellControl{});
  Impact out;
  long touching_steps = 0;
  bool started = false;
  for (int step = 0; step < 1000000; ++step) {
    sim.run(1);
    const double f = sim.grains().force[0].norm();
    const bool touching = !sim.contacts().touching.empty() && sim.contacts().touching[0];
    if (touching) {
      started = true;
      ++touching_steps;
    } else if (started) {
      break;
    }
    out.peak_force = std::max(out.peak_force, f);
  }
  out.duration = touching_steps * dt;
  // Before: v_0 - v_1 = +v0 (approach); after: -e v0.
  out.restitution = -(sim.grains().velocity[0].x() - sim.grains().velocity[1].x()) / v0;
  return out;
}

// RK4 of m* h'' = -max(0, k h^1.5 + 2 zeta sqrt(m* K_N(h)) h'), from h = 0, h' = v0,
// until h returns to 0; returns -h'/v0 there.
double restitution_reference(double v0, double zeta, double dt) {
  auto acc = [&](double h, double hd) {
    if (h <= 0.0) return 0.0;
    const double kn = 1.5 * kK * std::sqrt(h);
    return -std::max(0.0, kK * h * std::sqrt(h) + 2 * zeta * std::sqrt(kMStar * kn) * hd) / kMStar;
  };
  double h = 0.0, hd = v0;
  for (long k = 0; k < 100000000; ++k) {
    const double k1h = hd, k1v = acc(h, hd);
    const double k2h = hd + 0.5 * dt * k1v, k2v = acc(h + 0.5 * dt * k1h, hd + 0.5 * dt * k1v);
    const double k3h = hd + 0.5 * dt * k2v, k3v = acc(h + 0.5 * dt * k2h, hd + 0.5 * dt * k2v);
    const double k4h = hd + dt * k3v, k4v = acc(h + dt * k3h, hd + dt * k3v);
    h += dt / 6 * (k1h + 2 * k2h + 2 * k3h + k4h);
    hd += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (h <= 0.0 && k > 0) return -hd / v0;
  }
  return -1.0;
}

}  // namespace

TEST(HertzImpact, DurationAndPeakForceMatchHertzTheory) {
  const double v0 = 0.1;
  const double h_max = std::pow(5.0 * kMStar * v0 * v0 / (4.0 * kK), 0.4);
  const double t_c = 2.0 * h_max / v0 * duration_integral();
  const double f_max = kK * std::pow(h_max, 1.5);
  EXPECT_NEAR(2.0 * duration_integral(), 2.9432, 1e-4);  // the classical constant
  const double dt = t_c / 2000;
  const Impact r = simulate(v0, 0.0, dt);
  // Duration is counted in whole steps: +-1 step = 5e-4 relative, bound 1e-3.
  EXPECT_NEAR(r.duration, t_c, 1e-3 * t_c);
  // Peak force: the sampled maximum is within O(dt^2) of the true one: 1e-4.
  EXPECT_NEAR(r.peak_force, f_max, 1e-4 * f_max);
  // Elastic: all the energy comes back (velocity Verlet, O(dt^2)): 1e-4.
  EXPECT_NEAR(r.restitution, 1.0, 1e-4);
}

TEST(HertzImpact, RestitutionFollowsTheDampingRatio) {
  const double v0 = 0.1;
  const double h_max = std::pow(5.0 * kMStar * v0 * v0 / (4.0 * kK), 0.4);
  const double dt = 2.0 * h_max / v0 * 1.4715 / 2000;
  double previous = 1.0;
  for (double zeta : {0.1, 0.3, 0.6, 0.98}) {
    const double e_ref = restitution_reference(v0, zeta, dt / 20);
    const Impact r = simulate(v0, zeta, dt);
    // The DEM step (dt = t_c/2000) against RK4: 2e-3 absolute covers the O(dt)
    // error of detecting separation and of the half-step damping velocity.
    EXPECT_NEAR(r.restitution, e_ref, 2e-3) << "zeta " << zeta;
    EXPECT_LT(r.restitution, previous) << "restitution must fall as zeta grows";
    previous = r.restitution;
    // Independence of the impact speed (a property of the Hertz-scaled damping).
    const Impact fast = simulate(4 * v0, zeta, dt * std::pow(4.0, -0.2));
    EXPECT_NEAR(fast.restitution, r.restitution, 2e-3) << "zeta " << zeta;
  }
}

}  // namespace packwave_test_hertz_impact
