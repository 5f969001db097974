// Declared parameters: a library struct whose fields are parameters lists them
// once, in a static `parameters(self, visit)` beside the fields, each with its
// name, unit, description and range. The configuration schema
// (config/config.cpp) and the state file (io/state_file.cpp) both read that
// list, so adding a parameter to such a struct is one field and one line of
// its list: the TOML key, the `packwave config --defaults` text, the range
// check and the state-file entry all follow.
#pragma once

#include <limits>

namespace packwave {

struct ParameterSpec {
  const char* name;  ///< key within its section, e.g. "mass_factor"
  const char* unit;  ///< SI unit, "-" for dimensionless
  const char* doc;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool max_exclusive = false;
};

/// Common ranges of ParameterSpec (min, max, exclusive bounds).
inline constexpr double kNoBound = std::numeric_limits<double>::infinity();

}  // namespace packwave
