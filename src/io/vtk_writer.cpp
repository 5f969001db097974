#include "io/vtk_writer.hpp"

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

void write_vtk(const std::filesystem::path& path, const Simulation& sim) {
  write_file_atomically(path, format_vtk_grains(sim));
  std::filesystem::path contacts = path;
  contacts.replace_filename(path.stem().string() + "_contacts" + path.extension().string());
  write_file_atomically(contacts, format_vtk_contacts(sim));
}

}  // namespace packwave
