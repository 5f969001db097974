#include "protocols/laboratory_pour.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/rng.hpp"

namespace packwave::laboratory_pour {

namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

double mean_cube(double d1, double d2) {
  if (d2 - d1 < 1e-12 * d2) return d1 * d1 * d1;
  return (std::pow(d2, 4) - std::pow(d1, 4)) / (4.0 * (d2 - d1));
}

Geometry geometry_of(const LaboratoryParams& p, const Material& m) {
  const double a = m.diameter;
  Geometry g;
  g.cylinder = p.container == Container::Cylinder;
  // Across, a margin of 2 a keeps the cylinder's grains from their periodic
  // images; along z, the floor 2 a above the cell's bottom and room for a
  // loose bed, its release slab and the piston above it.
  g.lx = g.ly = g.cylinder ? (p.width + 2.0) * a : p.width * a;
  g.floor = 2.0 * a;
  g.lz = g.floor + (1.5 * p.height + 8.0) * a;
  g.cx = 0.5 * g.lx;
  g.cy = 0.5 * g.ly;
  g.rc = 0.5 * p.width * a;
  g.area = g.cylinder ? kPi * g.rc * g.rc : g.lx * g.ly;
  return g;
}

Geometry geometry_of(const Simulation& sim, const LaboratoryParams& p) {
  Geometry g = geometry_of(p, sim.material());
  const int floor = sim.walls().find("floor");
  if (floor >= 0) g.floor = sim.walls().walls[floor].base;
  return g;
}

double bed_surface(const Simulation& sim, double floor) {
  const Grains& g = sim.grains();
  std::vector<std::uint8_t> touches(static_cast<size_t>(g.size()), 0);
  const auto pairs = sim.neighbors().pairs();
  const auto& flags = sim.contacts().touching;
  for (size_t p = 0; p < pairs.size() && p < flags.size(); ++p)
    if (flags[p]) touches[pairs[p].i] = touches[pairs[p].j] = 1;
  for (const WallContacts& w : sim.walls().contacts)
    for (size_t k = 0; k < w.touching.size(); ++k) touches[k] |= w.touching[k];
  double top = floor;
  for (Index k = 0; k < g.size(); ++k)
    if (touches[k]) top = std::max(top, (sim.cell().matrix() * g.reduced[k]).z() + g.radius[k]);
  return top;
}

Batch release_batch(const Simulation* sim, const Geometry& geo, const Material& m,
                    const std::vector<double>& diameters, Index first, Index count, std::int64_t batch,
                    std::uint64_t seed) {
  const double a = m.diameter;
  double r_max = 0.0;
  for (double d : diameters) r_max = std::max(r_max, 0.5 * d);
  const double surface = sim ? bed_surface(*sim, geo.floor) : geo.floor;
  const double lo = surface + r_max + 0.1 * a, hi = lo + kSlab * a;
  // The grains already near the slab, for the overlap test.
  std::vector<Vec3> near;
  std::vector<double> near_r;
  if (sim) {
    const Grains& g = sim->grains();
    for (Index k = 0; k < g.size(); ++k) {
      const Vec3 x = sim->cell().matrix() * g.reduced[k];
      if (x.z() + g.radius[k] > lo - r_max) {
        near.push_back(x);
        near_r.push_back(g.radius[k]);
      }
    }
  }
  Batch out;
  auto overlaps = [&](const Vec3& x, double r, const std::vector<Vec3>& others,
                      const std::vector<double>& radii) {
    for (size_t k = 0; k < others.size(); ++k) {
      Vec3 d = others[k] - x;
      if (!geo.cylinder) {  // periodic across: the nearest image
        d.x() -= geo.lx * std::round(d.x() / geo.lx);
        d.y() -= geo.ly * std::round(d.y() / geo.ly);
      }
      const double c = r + radii[k];
      if (d.squaredNorm() < c * c) return true;
    }
    return false;
  };
  constexpr int kAttempts = 200;
  for (Index q = 0; q < count; ++q) {
    const double r = 0.5 * diameters[first + q];
    bool placed = false;
    for (int attempt = 0; attempt < kAttempts && !placed; ++attempt) {
      const std::uint64_t id = (static_cast<std::uint64_t>(q) * kAttempts + attempt) * 3;
      auto u = [&](int c) {
        return random_uniform(seed, RngStream::LaboratoryPositions, static_cast<std::uint64_t>(batch),
                              id + c);
      };
      Vec3 x;
      if (geo.cylinder) {
        // Uniform over the disc the centre may take (a gap of 1 % of a to the wall).
        const double rho = std::sqrt(u(0)) * (geo.rc - r - 0.01 * a), phi = 2.0 * kPi * u(1);
        x = Vec3(geo.cx + rho * std::cos(phi), geo.cy + rho * std::sin(phi), 0.0);
      } else {
        x = Vec3(u(0) * geo.lx, u(1) * geo.ly, 0.0);
      }
      x.z() = lo + u(2) * (hi - lo);
      if (overlaps(x, r, near, near_r) || overlaps(x, r, out.x, out.radius)) continue;
      out.x.push_back(x);
      out.radius.push_back(r);
      placed = true;
    }
    if (!placed) break;  // the rest wait for the next batch
  }
  return out;
}

Grains grains_of(const Batch& b, const Material& m, const Geometry& geo, double speed) {
  const Mat3 h = Vec3(geo.lx, geo.ly, geo.lz).asDiagonal();
  std::vector<Vec3> s;
  for (const Vec3& x : b.x) s.push_back(h.inverse() * x);
  Grains g = Grains::make(m, b.radius, s);
  for (Vec3& v : g.velocity) v = Vec3(0.0, 0.0, -speed);
  return g;
}

Index batch_capacity(const LaboratoryParams& p, const Material& m, const Geometry& geo) {
  const double a = m.diameter;
  const double v_mean = kPi / 6.0 * mean_cube(p.size_min * a, p.size_max * a);
  return std::max<Index>(1, static_cast<Index>(kBatchFill * geo.area * kSlab * a / v_mean));
}

double fall_speed(const LaboratoryParams& p, const Material& m) {
  return std::sqrt(2.0 * p.gravity * p.drop_height * m.diameter);
}

}  // namespace packwave::laboratory_pour
