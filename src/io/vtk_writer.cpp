#include "io/vtk_writer.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include <type_traits>

#include "dynamics/contact_view.hpp"
#include "io/atomic_file.hpp"

namespace packwave {

namespace {

std::string header(size_t points, size_t cells) {
  return fmt::format(
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
      "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"{}\" "
      "NumberOfCells=\"{}\">\n",
      points, cells);
}

constexpr const char* kFooter = "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";

template <class F>
std::string vector_array(const char* name, size_t n, F&& get) {
  std::string s = fmt::format(
      "<DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"3\" format=\"ascii\">\n", name);
  for (size_t k = 0; k < n; ++k) {
    const Vec3 v = get(k);
    s += fmt::format("{:.9g} {:.9g} {:.9g}\n", v[0], v[1], v[2]);
  }
  return s + "</DataArray>\n";
}

template <class F>
std::string scalar_array(const char* name, const char* type, size_t n, F&& get) {
  std::string s = fmt::format("<DataArray type=\"{}\" Name=\"{}\" format=\"ascii\">\n", type, name);
  for (size_t k = 0; k < n; ++k) {
    const auto v = get(k);
    if constexpr (std::is_integral_v<decltype(v)>)
      s += fmt::format("{}\n", v);
    else
      s += fmt::format("{:.9g}\n", v);
  }
  return s + "</DataArray>\n";
}

}  // namespace

std::string format_vtk_grains(const Simulation& sim) {
  const Grains& g = sim.grains();
  const auto n = static_cast<size_t>(g.size());
  std::vector<int> contacts(n, 0);
  for (const ContactView& c : touching_contacts(sim)) {
    ++contacts[c.i];
    ++contacts[c.j];
  }
  std::string s = header(n, n);
  s += "<Points>\n" +
       vector_array("position", n, [&](size_t k) { return sim.cell().to_cartesian(g.reduced[k]); }) +
       "</Points>\n";
  s += "<Cells>\n";
  s += scalar_array("connectivity", "Int64", n, [](size_t k) { return k; });
  s += scalar_array("offsets", "Int64", n, [](size_t k) { return k + 1; });
  s += scalar_array("types", "UInt8", n, [](size_t) { return 1; });  // VTK_VERTEX
  s += "</Cells>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  s += scalar_array("radius", "Float64", n, [&](size_t k) { return g.radius[k]; });
  s += scalar_array("contacts", "Int32", n, [&](size_t k) { return contacts[k]; });
  s += vector_array("velocity", n, [&](size_t k) { return g.velocity[k]; });
  s += vector_array("angular_velocity", n, [&](size_t k) { return g.omega[k]; });
  s += vector_array("force", n, [&](size_t k) { return g.force[k]; });
  s += "</PointData>\n";
  return s + kFooter;
}

std::string format_vtk_contacts(const Simulation& sim) {
  const Grains& g = sim.grains();
  const std::vector<ContactView> touching = touching_contacts(sim);
  const size_t m = touching.size();
  std::string s = header(2 * m, m);
  s += "<Points>\n" +
       vector_array("position", 2 * m,
                    [&](size_t k) {
                      const ContactView& c = touching[k / 2];
                      const Vec3 xi = sim.cell().to_cartesian(g.reduced[c.i]);
                      return k % 2 == 0 ? xi : Vec3(xi + c.branch);
                    }) +
       "</Points>\n";
  s += "<Cells>\n";
  s += scalar_array("connectivity", "Int64", 2 * m, [](size_t k) { return k; });
  s += scalar_array("offsets", "Int64", m, [](size_t k) { return 2 * (k + 1); });
  s += scalar_array("types", "UInt8", m, [](size_t) { return 3; });  // VTK_LINE
  s += "</Cells>\n<CellData Scalars=\"normal_force\">\n";
  s += scalar_array("normal_force", "Float64", m, [&](size_t k) { return touching[k].normal_elastic; });
  s += scalar_array("tangential_force", "Float64", m,
                    [&](size_t k) { return touching[k].tangential_force.norm(); });
  s += "</CellData>\n";
  return s + kFooter;
}

std::string format_vtk_walls(const Simulation& sim) {
  // A plane as one quad over the cell's cross-section; the cylinder as kSides
  // quads around its axis, from the floor (or the cell's bottom) to the piston
  // (or the cell's top).
  constexpr int kSides = 48;
  const WallSet& set = sim.walls();
  const Mat3& h = sim.cell().matrix();
  const Vec3 e0 = h.col(0), e1 = h.col(1);
  const int floor = set.find("floor"), piston = set.find("piston");
  const double z0 = floor >= 0 ? set.walls[floor].position : 0.0;
  const double z1 = piston >= 0 ? set.walls[piston].position : h(2, 2);
  std::vector<Vec3> points;
  std::vector<int> cell_wall;
  for (size_t w = 0; w < set.walls.size(); ++w) {
    const Wall& wall = set.walls[w];
    if (wall.shape == WallShape::Plane) {
      const Vec3 z(0.0, 0.0, wall.position);
      for (const Vec3& p : {Vec3(z), Vec3(z + e0), Vec3(z + e0 + e1), Vec3(z + e1)}) points.push_back(p);
      cell_wall.push_back(static_cast<int>(w));
    } else {
      for (int k = 0; k < kSides; ++k) {
        const double a0 = 2.0 * std::numbers::pi * k / kSides, a1 = 2.0 * std::numbers::pi * (k + 1) / kSides;
        auto at = [&](double a, double z) {
          return Vec3(wall.center_x + wall.radius * std::cos(a), wall.center_y + wall.radius * std::sin(a),
                      z + wall.position);
        };
        for (const Vec3& p : {at(a0, z0), at(a1, z0), at(a1, z1), at(a0, z1)}) points.push_back(p);
        cell_wall.push_back(static_cast<int>(w));
      }
    }
  }
  const size_t m = cell_wall.size();
  std::string s = header(points.size(), m);
  s += "<Points>\n" + vector_array("position", points.size(), [&](size_t k) { return points[k]; }) +
       "</Points>\n";
  s += "<Cells>\n";
  s += scalar_array("connectivity", "Int64", points.size(), [](size_t k) { return k; });
  s += scalar_array("offsets", "Int64", m, [](size_t k) { return 4 * (k + 1); });
  s += scalar_array("types", "UInt8", m, [](size_t) { return 9; });  // VTK_QUAD
  s += "</Cells>\n<CellData Scalars=\"wall\">\n";
  s += scalar_array("wall", "Int32", m, [&](size_t k) { return cell_wall[k]; });
  s += vector_array("wall_force", m, [&](size_t k) { return set.walls[cell_wall[k]].force; });
  s += "</CellData>\n";
  return s + kFooter;
}

void write_vtk(const std::filesystem::path& path, const Simulation& sim) {
  auto beside = [&](const char* suffix) {
    std::filesystem::path p = path;
    p.replace_filename(path.stem().string() + suffix + path.extension().string());
    return p;
  };
  write_file_atomically(path, format_vtk_grains(sim));
  write_file_atomically(beside("_contacts"), format_vtk_contacts(sim));
  if (!sim.walls().walls.empty()) write_file_atomically(beside("_walls"), format_vtk_walls(sim));
}

}  // namespace packwave
