// LAMMPS data files with `atom_style sphere`, so that packings can be exchanged
// with LAMMPS users (https://docs.lammps.org/read_data.html).
//
// Read: the header keywords `atoms`, `atom types`, `xlo xhi`, `ylo yhi`,
// `zlo zhi`, `xy xz yz`; the `Atoms` section with lines
// `id type diameter density x y z [ix iy iz]`; the optional `Velocities`
// section with `id vx vy vz wx wy wz`. Other sections are skipped. The cell of
// LAMMPS is H = [[lx, xy, xz], [0, ly, yz], [0, 0, lz]] with origin (xlo, ylo, zlo).
// Grain masses come from each atom's diameter and density (as LAMMPS computes
// them); the elastic constants from the configured material.
//
// Write: the same format, triclinic when H has tilt. A general H is first
// rotated to LAMMPS's upper-triangular form (QR decomposition); velocities and
// angular velocities are rotated with it. The velocities written are the
// fluctuating ones, v~.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "dynamics/simulation.hpp"

namespace packwave {

struct LammpsPacking {
  PeriodicCell cell;
  std::vector<double> radius;
  std::vector<double> density;  ///< per grain [kg/m^3]
  std::vector<Vec3> reduced;
  std::vector<Vec3> velocity;
  std::vector<Vec3> omega;
};

/// Parse a data file. Throws InputError naming the file and the line.
[[nodiscard]] LammpsPacking read_lammps_data(const std::filesystem::path& path);
[[nodiscard]] LammpsPacking parse_lammps_data(const std::string& text, const std::string& source);

/// Grains (mass and inertia from each grain's density) of a parsed packing.
[[nodiscard]] Grains grains_from_lammps(const LammpsPacking& packing);

[[nodiscard]] std::string format_lammps_data(const Simulation& sim);
void write_lammps_data(const std::filesystem::path& path, const Simulation& sim);

}  // namespace packwave
