#include "dynamics/walls.hpp"

#include <algorithm>
#include <cmath>

namespace packwave {

HertzMindlinParams wall_law(const Material& grains, const WallMaterial& wall, LeverArm lever,
                            double stiffness_scale) {
  // MODEL.md s.10: 1/E* = (1 - nu_g^2)/E_g + (1 - nu_w^2)/E_w and
  // 1/G* = (2 - nu_g)/G_g + (2 - nu_w)/G_w with G = E / (2 (1 + nu)).
  const double ng = grains.poisson_ratio, nw = wall.poisson_ratio;
  const double e_star = 1.0 / ((1.0 - ng * ng) / grains.young_modulus + (1.0 - nw * nw) / wall.young_modulus);
  const double gg = grains.young_modulus / (2.0 * (1.0 + ng));
  const double gw = wall.young_modulus / (2.0 * (1.0 + nw));
  const double g_star = 1.0 / ((2.0 - ng) / gg + (2.0 - nw) / gw);
  // The pair law's K_T / K_N = 2 (1 - nu) / (2 - nu) = r is inverted by the
  // same form: nu = 2 (1 - r) / (2 - r).
  const double r = 4.0 * g_star / e_star;
  HertzMindlinParams law;
  law.plane_strain_modulus = 2.0 * e_star * stiffness_scale;
  law.poisson_ratio = 2.0 * (1.0 - r) / (2.0 - r);
  law.friction = wall.friction;
  law.damping_ratio = wall.damping_ratio;
  law.lever_arm = lever;
  return law;
}

double cylinder_reduced_radius(double r, double rc) {
  const double ra = 1.0 / (1.0 / r - 1.0 / rc);
  return std::sqrt(ra * r);
}

Vec3 WallSet::gravity_at(double t) const {
  if (gravity_ramp <= 0.0) return t >= gravity_start ? gravity : Vec3::Zero();
  const double f = std::clamp((t - gravity_start) / gravity_ramp, 0.0, 1.0);
  return f * gravity;
}

void WallSet::resize(Index grains) {
  contacts.resize(walls.size());
  for (WallContacts& c : contacts) {
    c.history.resize(static_cast<size_t>(grains));
    c.normal_force.resize(static_cast<size_t>(grains), 0.0);
    c.touching.resize(static_cast<size_t>(grains), 0);
    c.bridged.resize(static_cast<size_t>(grains), 0);
  }
}

void WallSet::advance(double t, double dt) {
  for (Wall& w : walls) {
    switch (w.drive) {
      case WallDrive::Fixed:
        w.velocity = 0.0;
        w.lateral_velocity.setZero();
        break;
      case WallDrive::Imposed: {
        // The position follows the imposed offset exactly; the velocity is that of the step.
        const Vec3 off = imposed_offset ? imposed_offset(t + dt) : Vec3::Zero();
        const Vec3 before = imposed_offset ? imposed_offset(t) : Vec3::Zero();
        const double next = w.base + off.z();
        w.velocity = (next - w.position) / dt;
        w.position = next;
        w.lateral_velocity = Vec3((off.x() - before.x()) / dt, (off.y() - before.y()) / dt, 0.0);
        w.center_x += dt * w.lateral_velocity.x();
        w.center_y += dt * w.lateral_velocity.y();
        break;
      }
      case WallDrive::Stress: {
        // M dv/dt = F_z + f sigma A - M gamma' v (header), semi-implicit Euler.
        // The damping is that of the piston's motion against the bed, in
        // proportion to the load it carries: a piston that touches no grain,
        // or a few loose ones, comes down under its load, at most at its
        // largest speed (damped at gamma, it crawled at 16 mm/s through the
        // loose surface of a poured bed: docs/laboratory.md).
        const double load = w.facing * w.target_stress * w.area;
        const double carried = load == 0.0 ? 1.0 : std::min(1.0, std::abs(w.force.z() / load));
        const double gamma = w.damping_rate * carried;
        double v = w.velocity + dt * ((w.force.z() + load) / w.mass - gamma * w.velocity);
        if (w.max_speed > 0.0) v = std::clamp(v, -w.max_speed, w.max_speed);
        w.velocity = v;
        w.position += dt * v;
        break;
      }
    }
  }
}

void WallSet::reset_tangential() {
  for (WallContacts& c : contacts)
    for (ContactHistory& h : c.history) h.tangential_force.setZero();
}

std::size_t WallSet::memory_bytes() const {
  std::size_t total = walls.capacity() * sizeof(Wall);
  for (const WallContacts& c : contacts)
    total += c.history.capacity() * sizeof(ContactHistory) + c.normal_force.capacity() * sizeof(double) +
             c.touching.capacity() + c.bridged.capacity();
  return total;
}

int WallSet::find(const std::string& name) const {
  for (size_t w = 0; w < walls.size(); ++w)
    if (walls[w].name == name) return static_cast<int>(w);
  return -1;
}

WallGap wall_gap(const Wall& wall, const Vec3& x, double r) {
  WallGap out;
  double gap = 0.0;
  if (wall.shape == WallShape::Plane) {
    gap = wall.facing * (x.z() - wall.position);
    if (!(gap < r)) return out;
    out.branch = Vec3(0.0, 0.0, -wall.facing * std::max(gap, 1e-6 * r));
    out.reduced_radius = r;
  } else {
    const Vec3 radial(x.x() - wall.center_x, x.y() - wall.center_y, 0.0);
    const double rho = radial.norm();
    gap = wall.radius - rho;
    if (!(gap < r) || rho == 0.0) return out;
    out.branch = (std::max(gap, 1e-6 * r) / rho) * radial;
    out.reduced_radius = cylinder_reduced_radius(r, wall.radius);
  }
  out.touching = true;
  out.overlap = r - out.branch.norm();
  return out;
}

WallSurfaceGap wall_surface_gap(const Wall& wall, const Vec3& x, double r) {
  WallSurfaceGap out;
  if (wall.shape == WallShape::Plane) {
    out.gap = wall.facing * (x.z() - wall.position) - r;
    out.toward = Vec3(0.0, 0.0, -wall.facing);
  } else {
    const Vec3 radial(x.x() - wall.center_x, x.y() - wall.center_y, 0.0);
    const double rho = radial.norm();
    out.gap = wall.radius - rho - r;
    out.toward = rho > 0.0 ? Vec3(radial / rho) : Vec3::UnitX();
  }
  return out;
}

namespace {
struct WallHit {  // a grain that touches the wall, as the law takes it
  Index grain;
  Vec3 branch;
  double reduced_radius;
};
}  // namespace

void add_body_forces(const BodyForceInput& in, Index b0, Index b1, const Vec3* x, Grains& g,
                     std::vector<WallContacts>& contacts, std::uint16_t* counts, Vec3* wall_force) {
  const std::vector<Wall>& walls = in.set->walls;
  const bool gravity = in.gravity != Vec3::Zero();
  if (gravity)
    for (Index k = b0; k < b1; ++k) g.force[k] += g.mass[k] * in.gravity;
  for (size_t w = 0; w < walls.size(); ++w) {
    const Wall& wall = walls[w];
    WallContacts& c = contacts[w];
    const HertzMindlinParams& law = in.laws[w];
    const Vec3 wall_velocity = wall.lateral_velocity + Vec3(0.0, 0.0, wall.velocity);
    Vec3 reaction = Vec3::Zero();
    // Most grains of a sample are away from each wall: they are told apart
    // first, without a branch, by the plane's own test (wall_gap's, the same
    // arithmetic) or, for the cylinder, by their axis distance well inside
    // R_c - r; the others, and those that touched it at the last pass, go
    // through wall_gap and the law. A contact that opened forgets its history
    // (the rest hold zeros: WallContacts). Without this screening the three
    // walls of a sample cost 17 % of a 32 000-grain periodic packing's step
    // when they touched none of its grains (docs/performance.md, "The walls'
    // test of the grains").
    thread_local std::vector<Index> near;
    near.resize(static_cast<size_t>(b1 - b0));
    Index* const candidate = near.data();
    const double* const radius = g.radius.data();
    const std::uint8_t* const was = c.touching.data();
    size_t m = 0;
    if (wall.shape == WallShape::Plane) {
      const double facing = wall.facing, position = wall.position;
      for (Index k = b0; k < b1; ++k) {
        candidate[m] = k;
        const bool apart = !(facing * (x[k].z() - position) < radius[k]);
        m += apart && !was[k] ? 0 : 1;
      }
    } else {
      const double cx = wall.center_x, cy = wall.center_y, rc = wall.radius;
      for (Index k = b0; k < b1; ++k) {
        candidate[m] = k;
        const double dx = x[k].x() - cx, dy = x[k].y() - cy, inner = rc - radius[k];
        const bool apart = inner > 0.0 && dx * dx + dy * dy < (1.0 - 1e-9) * inner * inner;
        m += apart && !was[k] ? 0 : 1;
      }
    }
    // The candidates that touch, their branch vectors and R*, then the law
    // on kLanes of them at a time (contact/lanes.hpp: element-wise, so each
    // contact has the bits it has alone), added in ascending grain order.
    thread_local std::vector<WallHit> hits;
    hits.resize(m);
    size_t nh = 0;
    for (size_t q = 0; q < m; ++q) {
      const Index k = candidate[q];
      const WallGap at = wall_gap(wall, x[k], radius[k]);
      if (!at.touching) {
        c.touching[k] = 0;
        c.history[k] = {};
        c.normal_force[k] = 0.0;
        continue;
      }
      hits[nh++] = {k, at.branch, at.reduced_radius};
    }
    for (size_t e0 = 0; e0 < nh; e0 += kLanes) {
      const int lanes = static_cast<int>(std::min<size_t>(kLanes, nh - e0));
      LawInput<Lanes> li;
      for (int l = 0; l < kLanes; ++l) {
        const WallHit& hit =
            hits[e0 + static_cast<size_t>(std::min(l, lanes - 1))];  // spare lanes repeat the last
        const Index k = hit.grain;
        const ContactHistory& hist = c.history[k];
        set_lane(li, l,
                 {lanes_of(hit.branch), lanes_of(Vec3(wall_velocity - g.velocity[k])), lanes_of(g.omega[k]),
                  Vec3T<double>{0.0, 0.0, 0.0}, radius[k], 0.0, hit.reduced_radius, g.mass[k],
                  lanes_of(hist.tangential_force), hist.tangential_stiffness});
      }
      const LawOutput<Lanes> res = hertz_mindlin_touching(law, li, in.dt);
      for (int l = 0; l < lanes; ++l) {
        const Index k = hits[e0 + static_cast<size_t>(l)].grain;
        const Vec3 f(res.force_on_i.x[l], res.force_on_i.y[l], res.force_on_i.z[l]);
        g.force[k] += f;
        g.torque[k] += Vec3(res.torque_i.x[l], res.torque_i.y[l], res.torque_i.z[l]);
        reaction -= f;
        c.history[k] = {Vec3(res.tangential_force.x[l], res.tangential_force.y[l], res.tangential_force.z[l]),
                        res.tangential_stiffness[l]};
        c.normal_force[k] = res.normal_total[l];
        c.touching[k] = 1;
        ++counts[k];
      }
    }
    wall_force[w] = reaction;
  }
}

}  // namespace packwave
