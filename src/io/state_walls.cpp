#include "io/state_walls.hpp"

#include <string>

#include "core/errors.hpp"

namespace packwave {

/// Version 5: gravity, the walls and, per wall, each grain's contact with it.
void put_walls(binary::Writer& w, const WallSet& set) {
  w.put(set.gravity);
  w.put(set.gravity_start);
  w.put(set.gravity_ramp);
  w.put(static_cast<std::uint64_t>(set.walls.size()));
  for (size_t k = 0; k < set.walls.size(); ++k) {
    const Wall& wall = set.walls[k];
    w.put_text(wall.name);
    w.put_text(std::string(to_string(wall.shape)));
    w.put_text(std::string(to_string(wall.drive)));
    for (double v : {wall.facing, wall.position, wall.base, wall.center_x, wall.center_y, wall.radius,
                     wall.velocity, wall.area, wall.target_stress, wall.mass, wall.damping_rate,
                     wall.max_speed, wall.material.young_modulus, wall.material.poisson_ratio,
                     wall.material.friction, wall.material.damping_ratio})
      w.put(v);
    w.put(wall.force);
    const WallContacts& c = set.contacts[k];
    for (size_t g = 0; g < c.history.size(); ++g) {
      w.put(c.history[g].tangential_force);
      w.put(c.history[g].tangential_stiffness);
      w.put(c.normal_force[g]);
      w.put(c.touching[g]);
    }
  }
}

WallSet get_walls(binary::Reader& r, size_t grains) {
  WallSet set;
  set.gravity = r.vec("gravity");
  set.gravity_start = r.real("gravity.start");
  set.gravity_ramp = r.real("gravity.ramp");
  const auto count = r.count("walls", 64, 3 * 4 + 19 * 8);
  for (std::uint64_t k = 0; k < count; ++k) {
    Wall wall;
    wall.name = r.text("wall.name");
    const auto shape = parse_enum<WallShape>(r.text("wall.shape"));
    const auto drive = parse_enum<WallDrive>(r.text("wall.drive"));
    if (!shape || !drive) throw InputError(r.source() + ": state file has a wall of unknown shape or drive");
    wall.shape = *shape;
    wall.drive = *drive;
    for (double* v : {&wall.facing, &wall.position, &wall.base, &wall.center_x, &wall.center_y, &wall.radius,
                      &wall.velocity, &wall.area, &wall.target_stress, &wall.mass, &wall.damping_rate,
                      &wall.max_speed, &wall.material.young_modulus, &wall.material.poisson_ratio,
                      &wall.material.friction, &wall.material.damping_ratio})
      *v = r.real("wall");
    wall.force = r.vec("wall.force");
    WallContacts c;
    c.history.resize(grains);
    c.normal_force.resize(grains);
    c.touching.resize(grains);
    for (size_t g = 0; g < grains; ++g) {
      c.history[g].tangential_force = r.vec("wall.history");
      c.history[g].tangential_stiffness = r.real("wall.history");
      c.normal_force[g] = r.real("wall.normal_force");
      c.touching[g] = r.get<std::uint8_t>("wall.touching");
      if (c.touching[g] > 1) throw InputError(r.source() + ": state file has an invalid wall touching flag");
      if (!c.touching[g]) {  // what the pass keeps of an open contact (dynamics/walls.hpp)
        c.history[g] = {};
        c.normal_force[g] = 0.0;
      }
    }
    set.walls.push_back(std::move(wall));
    set.contacts.push_back(std::move(c));
  }
  return set;
}

}  // namespace packwave
