// Packing files: the one owner of which file formats a packing can be read
// from and written to, and how each is recognised.
//   .pwstate      packwave state (io/state_file.hpp), recognised by its magic
//   .data, .lmp   LAMMPS data file, atom_style sphere (io/lammps_data.hpp)
//   .vtu          VTK unstructured grid, grains and contacts (write only;
//                 io/vtk_writer.hpp)
#pragma once

#include <filesystem>
#include <string>

#include "core/names.hpp"
#include "dynamics/simulation.hpp"

namespace packwave {

enum class PackingFormat { State, LammpsData, Vtk };
/// "format" of `packwave info`.
template <>
struct EnumNames<PackingFormat> {
  static constexpr std::string_view what = "packing format";
  static constexpr std::array table{std::pair{PackingFormat::State, "packwave-state"},
                                    std::pair{PackingFormat::LammpsData, "lammps-data"},
                                    std::pair{PackingFormat::Vtk, "vtk"}};
};

/// The format of an input packing from its first bytes and its name: a file
/// that starts with the state magic, or is named .pwstate, is a state (a
/// damaged one is then reported as such, not read as LAMMPS).
[[nodiscard]] PackingFormat input_format(const std::filesystem::path& path, const std::string& bytes);
/// The format of an output from its extension; InputError naming the file and
/// the extensions known.
[[nodiscard]] PackingFormat output_format(const std::filesystem::path& path);

/// The directory of an output file must exist before a run starts (InputError).
void check_output_path(const std::filesystem::path& path);
/// Write `sim` in the format of the extension, atomically.
void write_packing(const std::filesystem::path& path, const Simulation& sim);

}  // namespace packwave
