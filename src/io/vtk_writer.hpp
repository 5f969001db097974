// VTK XML unstructured-grid output (.vtu) for ParaView
// (https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html).
//
// Two files (three with walls): the grains as points (with point data radius [m], velocity [m/s],
// angular velocity [rad/s], force [N], contacts), and the force-carrying
// contacts as line cells from the centre of i to the centre of (the image of) j,
// with cell data normal force F_N^e [N] and tangential force |F_T| [N]. Glyph the
// grains with "Sphere" scaled by "radius" (scale factor 1). The walls
// (dynamics/walls.hpp), when there are any, as quads (a plane over the cell's
// cross-section, the cylinder around its axis between floor and piston) with
// cell data the wall's index and the grains' force on it [N].
#pragma once

#include <filesystem>
#include <string>

#include "dynamics/simulation.hpp"

namespace packwave {

[[nodiscard]] std::string format_vtk_grains(const Simulation& sim);
[[nodiscard]] std::string format_vtk_contacts(const Simulation& sim);
[[nodiscard]] std::string format_vtk_walls(const Simulation& sim);

/// Writes `path` (grains), the same name with "_contacts" before the
/// extension (contacts) and, with walls, with "_walls", atomically.
void write_vtk(const std::filesystem::path& path, const Simulation& sim);

}  // namespace packwave
