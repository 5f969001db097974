// JSON of the command line's --json output, summary files and pulse files,
// through nlohmann-json (Debian's nlohmann-json3-dev): the library's types as
// JSON values. Non-finite numbers become null (JSON has no NaN).
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "core/types.hpp"

namespace packwave {

using Json = nlohmann::ordered_json;

/// A dense matrix as an array of rows.
template <class Derived>
[[nodiscard]] Json json_matrix(const Eigen::MatrixBase<Derived>& m) {
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

/// The text of a JSON value, indented by 2 (the files and --json output).
[[nodiscard]] inline std::string json_text(const Json& j) { return j.dump(2); }

/// Parse a JSON file; InputError naming the file when it is not JSON.
[[nodiscard]] Json read_json(const std::filesystem::path& path);

}  // namespace packwave
