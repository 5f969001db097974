#include "io/json.hpp"

#include <fmt/format.h>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"

namespace packwave {

Json read_json(const std::filesystem::path& path) {
  try {
    return Json::parse(read_file(path));
  } catch (const Json::parse_error& e) {
    throw InputError(fmt::format("{}: not a JSON file: {}", path.string(), e.what()));
  }
}

}  // namespace packwave
