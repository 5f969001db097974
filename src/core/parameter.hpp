// Declared parameters: a library struct whose fields are parameters lists them
// once, in a static `parameters(self, visit)` beside the fields, each with its
// name, unit, description and range. The configuration schema
// (config/config.cpp) reads every such list, and the state file
// (io/state_file.cpp) the cell law's, so adding a parameter to such a struct is one field and one line of
// its list: the TOML key, the `packwave config --defaults` text, the range
// check, the command line's and the Python package's checks of an override of
// it (config/config.hpp, declared_value_error) all follow. Members may be
// numbers, booleans, enums with a name table (core/names.hpp), texts, and
// lists of numbers or texts.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace packwave {

struct ParameterSpec {
  const char* name;  ///< key within its section, e.g. "mass_factor"
  const char* unit;  ///< SI unit, "-" for dimensionless
  const char* doc;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool max_exclusive = false;
  /// For a text or a list of texts: the names it may take (empty: any). An
  /// enum member takes its table's names (core/names.hpp) without this.
  std::vector<std::string> (*choices)() = nullptr;
};

/// Common ranges of ParameterSpec (min, max, exclusive bounds).
inline constexpr double kNoBound = std::numeric_limits<double>::infinity();

}  // namespace packwave
