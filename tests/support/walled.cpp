#include "support/walled.hpp"

#include <cmath>

#include "support/packings.hpp"

namespace packwave::test {

namespace {

/// A floor at z = floor and a piston at z = top facing down, with the area of
/// the box's cross-section, the piston loaded by `force`.
WallSet floor_and_piston(double floor, double top, double area, double force, double mu) {
  WallMaterial wm;
  wm.friction = mu;
  wm.damping_ratio = 0.0;
  WallSet set;
  Wall fl;
  fl.name = "floor";
  fl.facing = 1.0;
  fl.position = fl.base = floor;
  fl.area = area;
  fl.material = wm;
  Wall piston = fl;
  piston.name = "piston";
  piston.facing = -1.0;
  piston.position = piston.base = top;
  piston.drive = WallDrive::Stress;
  piston.target_stress = force / area;
  set.walls = {fl, piston};
  return set;
}

HertzMindlinParams wall_law_of(const Material& m, const HertzMindlinParams& law, double mu) {
  WallMaterial wm;
  wm.friction = mu;
  wm.damping_ratio = 0.0;
  return wall_law(m, wm, law.lever_arm);
}

}  // namespace

Chain chain(const Material& m, int n, double f, double mu) {
  const double r = 0.5 * m.diameter;
  const HertzMindlinParams law = law_of(m, mu, 0.0);
  const HertzMindlinParams wl = wall_law_of(m, law, mu);
  const double hp = law.overlap_for_force(0.5 * r, f), hw = wl.overlap_for_force(r, f);
  std::vector<Vec3> s;
  std::vector<double> radii;
  const double spacing = 2.0 * r - hp;
  const double floor = 2.0 * r;
  const double height = 2.0 * (r - hw) + (n - 1) * spacing;
  const Vec3 box(4.0 * r, 4.0 * r, floor + height + 4.0 * r);
  for (int k = 0; k < n; ++k) {
    s.push_back(Vec3(0.5, 0.5, (floor + r - hw + k * spacing) / box.z()));
    radii.push_back(r);
  }
  const double mass = m.sphere_mass(r);
  const double k_wall = wl.normal_stiffness(r, hw);
  IntegrationParams ip;
  ip.time_step = 0.05 * std::sqrt(mass / k_wall);
  ip.skin = 0.1 * m.diameter;
  Chain c{Simulation(m, law, PeriodicCell(Mat3(box.asDiagonal())), Grains::make(m, radii, s), ip,
                     CellControl{CellDrive::fixed(), CellLaw{}}, 1)};
  c.k_pair = law.normal_stiffness(0.5 * r, hp);
  c.k_wall = k_wall;
  c.mass = c.sim.grains().mass[0];
  c.spacing = spacing;
  c.sim.set_walls(floor_and_piston(floor, floor + height, box.x() * box.y(), f, mu));
  c.sim.compute_forces();
  return c;
}

FccColumn fcc_column(const Material& m, int layers, int cells, double overlap, double mu) {
  const double r = 0.5 * m.diameter;
  const HertzMindlinParams law = law_of(m, mu, 0.0);
  const HertzMindlinParams wl = wall_law_of(m, law, mu);
  const double a = std::sqrt(2.0) * (2.0 * r - overlap);
  const double wall_force = 2.0 * std::sqrt(2.0) * law.normal_force(0.5 * r, overlap);
  const double hw = wl.overlap_for_force(r, wall_force);
  const double floor = 2.0 * r, side = cells * a;
  const double top = floor + 2.0 * (r - hw) + (layers - 1) * 0.5 * a;
  const Vec3 box(side, side, top + 4.0 * r);
  std::vector<Vec3> s;
  for (int k = 0; k < layers; ++k) {
    const double z = floor + r - hw + k * 0.5 * a;
    const double shift = (k % 2) * 0.5;  // the odd layers sit over the even ones' holes
    for (int i = 0; i < cells; ++i)
      for (int j = 0; j < cells; ++j)
        for (const auto& [u, v] : {std::pair{0.0, 0.0}, std::pair{0.5, 0.5}})
          s.push_back(Vec3((i + u + shift) / cells, (j + v) / cells, z / box.z()));
  }
  const std::vector<double> radii(s.size(), r);
  const double mass = m.sphere_mass(r);
  const double k_normal = law.normal_stiffness(0.5 * r, overlap), k_wall = wl.normal_stiffness(r, hw);
  IntegrationParams ip;
  ip.time_step = 0.05 * std::sqrt(mass / std::max(k_wall, 4.0 * k_normal));
  ip.skin = 0.05 * m.diameter;
  FccColumn c{Simulation(m, law, PeriodicCell(Mat3(box.asDiagonal())), Grains::make(m, radii, s), ip,
                         CellControl{CellDrive::fixed(), CellLaw{}}, 1)};
  c.layers = layers;
  c.per_layer = 2 * cells * cells;
  c.lattice = a;
  c.pair_force = law.normal_force(0.5 * r, overlap);
  c.k_normal = k_normal;
  c.k_tangential = law.tangential_ratio() * k_normal;
  c.k_wall = k_wall;
  c.mass = c.sim.grains().mass[0];
  c.sim.set_walls(floor_and_piston(floor, top, side * side, c.per_layer * wall_force, mu));
  c.sim.compute_forces();
  return c;
}

}  // namespace packwave::test
