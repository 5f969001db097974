#include "analysis/laboratory_measures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "dynamics/contact_view.hpp"

namespace packwave {

namespace {

constexpr double kPi = std::numbers::pi;

/// The sample's bounds from its walls (header).
struct Bounds {
  int floor = -1, piston = -1, side = -1;
  double z0 = 0.0, z1 = 0.0, area = 0.0;
  double cx = 0.0, cy = 0.0, rc = 0.0;
};

Bounds bounds_of(const Simulation& sim, const std::vector<Vec3>& x) {
  const WallSet& set = sim.walls();
  Bounds b;
  b.floor = set.find("floor");
  b.piston = set.find("piston");
  b.side = set.find("side");
  b.z0 = b.floor >= 0 ? set.walls[b.floor].position : std::numeric_limits<double>::quiet_NaN();
  if (b.piston >= 0) {
    b.z1 = set.walls[b.piston].position;
  } else {
    b.z1 = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < x.size(); ++k) b.z1 = std::max(b.z1, x[k].z() + sim.grains().radius[k]);
  }
  if (b.side >= 0) {
    const Wall& s = set.walls[b.side];
    b.cx = s.center_x;
    b.cy = s.center_y;
    b.rc = s.radius;
    b.area = kPi * s.radius * s.radius;
  } else {
    const Mat3& h = sim.cell().matrix();
    b.area = h.col(0).cross(h.col(1)).norm();
  }
  return b;
}

std::vector<Vec3> positions(const Simulation& sim) {
  std::vector<Vec3> x(sim.grains().reduced.size());
  for (size_t k = 0; k < x.size(); ++k) x[k] = sim.cell().matrix() * sim.grains().reduced[k];
  return x;
}

}  // namespace

std::vector<int> contact_counts(const Simulation& sim, const std::vector<ContactView>& pairs) {
  std::vector<int> count(static_cast<size_t>(sim.grains().size()), 0);
  for (const ContactView& c : pairs) {
    ++count[c.i];
    ++count[c.j];
  }
  for (const WallContacts& w : sim.walls().contacts)
    for (size_t k = 0; k < w.touching.size(); ++k) count[k] += w.touching[k];
  return count;
}

double sphere_slab_volume(double r, double zc, double z1, double z2) {
  const double lo = std::max(-r, z1 - zc), hi = std::min(r, z2 - zc);
  if (!(hi > lo)) return 0.0;
  auto f = [r](double u) { return r * r * u - u * u * u / 3.0; };
  return kPi * (f(hi) - f(lo));
}

LaboratoryMeasures measure_laboratory(const Simulation& sim, double core_margin) {
  const std::vector<Vec3> x = positions(sim);
  const Bounds b = bounds_of(sim, x);
  const WallSet& set = sim.walls();
  const Grains& g = sim.grains();
  LaboratoryMeasures m;
  m.floor = b.z0;
  m.top = b.z1;
  m.area = b.area;
  const double height = b.z1 - b.z0;
  if (b.piston >= 0) m.sigma_top = set.walls[b.piston].force.z() / b.area;
  if (b.floor >= 0) m.sigma_bottom = -set.walls[b.floor].force.z() / b.area;
  if (b.side >= 0) {
    double sum = 0.0;
    for (double f : set.contacts[b.side].normal_force) sum += f;
    m.sigma_lateral = sum / (2.0 * kPi * b.rc * height);
  } else {
    const Mat3& s = sim.stress();
    m.sigma_lateral = 0.5 * (s(0, 0) + s(1, 1)) * sim.cell().volume() / (b.area * height);
  }
  const double vertical = 0.5 * (m.sigma_top + m.sigma_bottom);
  m.k0 = vertical > 0.0 ? m.sigma_lateral / vertical : std::numeric_limits<double>::quiet_NaN();
  m.janssen_ratio =
      m.sigma_top > 0.0 ? m.sigma_bottom / m.sigma_top : std::numeric_limits<double>::quiet_NaN();

  // Solid fraction, whole and in the core.
  const double c0 = b.z0 + core_margin, c1 = b.z1 - core_margin;
  const double core_radius = b.side >= 0 ? b.rc - core_margin : 0.0;
  const double core_area = b.side >= 0 ? kPi * core_radius * core_radius : b.area;
  double solid = 0.0, core_solid = 0.0;
  std::vector<bool> in_core(x.size(), false);
  for (size_t k = 0; k < x.size(); ++k) {
    const double r = g.radius[k];
    solid += sphere_slab_volume(r, x[k].z(), b.z0, b.z1);
    const bool across = b.side < 0 || std::hypot(x[k].x() - b.cx, x[k].y() - b.cy) < core_radius;
    if (across && c1 > c0) {
      core_solid += sphere_slab_volume(r, x[k].z(), c0, c1);
      in_core[k] = x[k].z() > c0 && x[k].z() < c1;
    }
  }
  m.phi = solid / (b.area * height);
  m.phi_core = (c1 > c0 && core_area > 0.0 && core_radius >= 0.0) ? core_solid / (core_area * (c1 - c0))
                                                                  : std::numeric_limits<double>::quiet_NaN();

  const std::vector<ContactView> pairs = touching_contacts(sim);
  const std::vector<int> count = contact_counts(sim, pairs);
  long core_contacts = 0, core_held = 0;
  for (size_t k = 0; k < x.size(); ++k) {
    if (!in_core[k]) continue;
    ++m.core_grains;
    if (count[k] >= 2) {
      ++core_held;
      core_contacts += count[k];
    }
  }
  m.z_star_core =
      core_held > 0 ? double(core_contacts) / double(core_held) : std::numeric_limits<double>::quiet_NaN();
  double nzz = 0.0;
  for (const ContactView& c : pairs) nzz += c.normal.z() * c.normal.z();
  m.contacts = static_cast<Index>(pairs.size());
  m.fabric_zz = pairs.empty() ? std::numeric_limits<double>::quiet_NaN() : nzz / double(pairs.size());
  return m;
}

std::vector<ProfileSlice> laboratory_profile(const Simulation& sim, double slice) {
  const std::vector<Vec3> x = positions(sim);
  const Bounds b = bounds_of(sim, x);
  const Grains& g = sim.grains();
  const WallSet& set = sim.walls();
  const int n = std::max(1, static_cast<int>(std::ceil((b.z1 - b.z0) / slice - 1e-9)));
  std::vector<ProfileSlice> out(static_cast<size_t>(n));
  std::vector<double> solid(out.size(), 0.0), szz(out.size(), 0.0);
  std::vector<long> contacts(out.size(), 0);
  auto slot = [&](double z) {
    return std::clamp(static_cast<int>(std::floor((z - b.z0) / slice)), 0, n - 1);
  };
  for (size_t k = 0; k < x.size(); ++k) {
    const double r = g.radius[k];
    const int lo = slot(x[k].z() - r), hi = slot(x[k].z() + r);
    for (int s = lo; s <= hi; ++s)
      solid[s] += sphere_slab_volume(r, x[k].z(), b.z0 + s * slice, b.z0 + (s + 1) * slice);
    ++out[slot(x[k].z())].grains;
  }
  // sigma_zz of a grain: -sum over its contacts of (c_k)_z (f_k)_z, c_k from
  // its centre to the contact point and f_k the force on it (positive in
  // compression), the sum over a slice's grains over the slice's volume.
  const std::vector<ContactView> pairs = touching_contacts(sim);
  for (const ContactView& c : pairs) {
    const Vec3 fi = -c.normal_force * c.normal + c.tangential_force;
    const int si = slot(x[c.i].z()), sj = slot(x[c.j].z());
    szz[si] -= c.lever_i * c.normal.z() * fi.z();
    szz[sj] -= (-c.lever_j * c.normal.z()) * (-fi.z());
    ++contacts[si];
    ++contacts[sj];
  }
  for (size_t w = 0; w < set.walls.size(); ++w) {
    const Wall& wall = set.walls[w];
    const WallContacts& wc = set.contacts[w];
    for (size_t k = 0; k < wc.touching.size(); ++k) {
      if (!wc.touching[k]) continue;
      const int s = slot(x[k].z());
      ++contacts[s];
      if (wall.shape != WallShape::Plane) {
        // The side's contact point is level with the centre (c_z = 0): nothing to sigma_zz.
        continue;
      }
      const Vec3 n(0.0, 0.0, -wall.facing);  // from the grain to the wall
      const double gap = wall.facing * (x[k].z() - wall.position);
      const Vec3 f = -wc.normal_force[k] * n + wc.history[k].tangential_force;
      szz[s] -= gap * n.z() * f.z();
    }
  }
  for (int s = 0; s < n; ++s) {
    ProfileSlice& p = out[s];
    const double z1 = b.z0 + s * slice, z2 = std::min(b.z1, z1 + slice);
    const double volume = b.area * (z2 - z1);
    p.z = 0.5 * (z1 + z2) - b.z0;
    p.phi = volume > 0.0 ? solid[s] / volume : 0.0;
    p.sigma_zz = volume > 0.0 ? szz[s] / volume : 0.0;
    p.coordination = p.grains > 0 ? double(contacts[s]) / double(p.grains) : 0.0;
  }
  return out;
}

}  // namespace packwave
