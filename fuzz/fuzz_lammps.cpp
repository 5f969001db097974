// libFuzzer target: the LAMMPS data-file reader (io/lammps_data.hpp), with
// the conversion to grains and the validation that `packwave info` applies.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/errors.hpp"
#include "io/lammps_data.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const packwave::LammpsPacking p = packwave::parse_lammps_data(text, "fuzz.data");
    (void)packwave::grains_from_lammps(p);
  } catch (const packwave::InputError&) {
  }
  return 0;
}
