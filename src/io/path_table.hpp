// The path table (DIR/path.csv of `packwave compress`): one row per step of a
// compression path. This header owns the format: one list of columns, each
// with its name, how it is written and how it is read back, so the writer and
// the reader (resume, the study tables) cannot disagree.
//
// Columns, in order: index, branch (loading|unloading), target_pressure [Pa],
// pressure [Pa], phi, z, z_star, x0, sliding_fraction, mean_normal_force [N],
// fabric_xx, fabric_yy, fabric_zz, equilibrium (true|false), steps,
// wall_seconds [s], residual_force, residual_torque, residual_stress,
// residual_kinetic (each over its scale, dynamics/equilibrium.hpp), B, G [Pa],
// V_P, V_S [m/s], rho [kg/m^3], B_voigt, G_voigt, B_emt, G_emt [Pa],
// floppy_modes, unstable_modes (elasticity/stiffness.hpp; a table without this
// column, written before it, is read with 0), moduli_status
// (ok|shifted|no-geometric|singular|...|skipped), moduli_seconds [s],
// sigma_xx, sigma_yy, sigma_zz [Pa], eps_xx, eps_yy, eps_zz (cumulative strain
// from the path's initial state, compression positive), K0 (mean lateral over
// axial stress), p (mean stress), q (axial minus mean lateral stress) [Pa],
// target_axial_strain (a triaxial step's target, 0 on pressure paths), eps_v
// (volumetric strain eps_xx + eps_yy + eps_zz, compression positive), q_over_p,
// friction_angle (the mobilised angle, asin((s_a - s_l) / (s_a + s_l)) with s_a
// the axial and s_l the mean lateral stress, degrees),
// fabric_anisotropy and force_anisotropy (the deviatoric part along the axis of
// the fabric tensor and of the force-weighted one), C11, C22, C33, C12, C13,
// C23, C44, C55, C66 [Pa] (the orthotropic entries of the 6 x 6 C), V_P_x,
// V_S_x, V_P_z, V_S_z [m/s] (Christoffel velocities along x and z, V_S the
// slower shear wave),
// bridges, separated_bridges (liquid bridges, and those between grains that do
// not touch), mean_bridge_force [N], capillary_pressure (the bridges' part of
// the mean stress, negative in tension) [Pa] (dynamics/capillary.hpp; 0 when
// dry; a table written before these four columns is read with 0),
// contact_numbers (grains with 0, 1, 2, ... contacts, ';'-separated), state
// (the file name of the state of the step, in the same directory).
// The moduli columns are empty when moduli_status is "skipped".
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace packwave {

struct PathRow {
  int index = 0;
  bool unloading = false;
  double target_pressure = 0.0, pressure = 0.0;
  double phi = 0.0, z = 0.0, z_star = 0.0, x0 = 0.0, sliding_fraction = 0.0, mean_normal_force = 0.0;
  double fabric_xx = 0.0, fabric_yy = 0.0, fabric_zz = 0.0;
  bool equilibrium = false;
  long steps = 0;
  double wall_seconds = 0.0;
  double residual_force = 0.0, residual_torque = 0.0, residual_stress = 0.0, residual_kinetic = 0.0;
  bool has_moduli = false;  ///< false: moduli_status "skipped", the moduli columns empty
  double B = 0.0, G = 0.0, V_P = 0.0, V_S = 0.0, rho = 0.0, B_voigt = 0.0, G_voigt = 0.0, B_emt = 0.0,
         G_emt = 0.0;
  long floppy_modes = 0;
  long unstable_modes = 0;
  std::string moduli_status = "skipped";
  double moduli_seconds = 0.0;
  double sigma_xx = 0.0, sigma_yy = 0.0, sigma_zz = 0.0, eps_xx = 0.0, eps_yy = 0.0, eps_zz = 0.0;
  double K0 = 0.0, p = 0.0, q = 0.0, target_axial_strain = 0.0, eps_v = 0.0, q_over_p = 0.0,
         friction_angle = 0.0, fabric_anisotropy = 0.0, force_anisotropy = 0.0;
  double C11 = 0.0, C22 = 0.0, C33 = 0.0, C12 = 0.0, C13 = 0.0, C23 = 0.0, C44 = 0.0, C55 = 0.0, C66 = 0.0;
  double V_P_x = 0.0, V_S_x = 0.0, V_P_z = 0.0, V_S_z = 0.0;
  long bridges = 0, separated_bridges = 0;
  double mean_bridge_force = 0.0, capillary_pressure = 0.0;
  std::vector<long> contact_numbers;
  std::string state;
};

/// The header line (column names, comma-separated, no newline).
[[nodiscard]] const std::string& path_table_header();
/// The names of the columns, in order.
[[nodiscard]] std::vector<std::string> path_table_columns();
[[nodiscard]] std::string format_path_row(const PathRow& row);
/// The whole table: header and rows.
[[nodiscard]] std::string format_path_table(const std::vector<PathRow>& rows);
/// Parse a path table; InputError naming `source`, the line and the column
/// when a field does not have its column's form.
[[nodiscard]] std::vector<PathRow> parse_path_table(const std::string& text, const std::string& source);
[[nodiscard]] std::vector<PathRow> read_path_table(const std::filesystem::path& path);

}  // namespace packwave
