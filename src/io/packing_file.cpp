#include "io/packing_file.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"
#include "io/lammps_data.hpp"
#include "io/state_file.hpp"
#include "io/vtk_writer.hpp"

namespace packwave {

PackingFormat input_format(const std::filesystem::path& path, const std::string& bytes) {
  if (bytes.rfind("PKWSTATE", 0) == 0 || path.extension() == kStateExtension) return PackingFormat::State;
  return PackingFormat::LammpsData;
}

PackingFormat output_format(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  if (ext == kStateExtension) return PackingFormat::State;
  if (ext == ".data" || ext == ".lmp") return PackingFormat::LammpsData;
  if (ext == ".vtu") return PackingFormat::Vtk;
  throw InputError(
      fmt::format("{}: unknown output extension '{}' (expected {}, .data or .lmp for LAMMPS, .vtu for VTK)",
                  path.string(), ext, kStateExtension));
}

void check_output_path(const std::filesystem::path& path) {
  const std::filesystem::path parent =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(parent))
    throw InputError(
        fmt::format("{}: the output directory {} does not exist", path.string(), parent.string()));
}

void write_packing(const std::filesystem::path& path, const Simulation& sim) {
  switch (output_format(path)) {
    case PackingFormat::State:
      save_state(path, sim);
      break;
    case PackingFormat::LammpsData:
      write_lammps_data(path, sim);
      break;
    case PackingFormat::Vtk:
      write_vtk(path, sim);
      break;
  }
}

}  // namespace packwave
