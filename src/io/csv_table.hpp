// A small CSV table (no quoting: packwave's tables hold numbers, words and
// file names without commas), read by header names: the one reader and writer
// of the CSV files of the project (path tables, study tables, overlays).
#pragma once

#include <fmt/format.h>

#include <sstream>
#include <string>
#include <vector>

#include "core/errors.hpp"

namespace packwave {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  /// Parse; every row must have as many fields as the header. `source` names
  /// the file in messages.
  static CsvTable parse(const std::string& text, const std::string& source) {
    CsvTable t;
    std::istringstream in(text);
    std::string line;
    size_t number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) continue;
      std::vector<std::string> fields;
      std::stringstream ss(line);
      std::string f;
      while (std::getline(ss, f, ',')) fields.push_back(f);
      if (line.back() == ',') fields.emplace_back();
      if (t.header.empty()) {
        t.header = fields;
        t.source = source;
        continue;
      }
      if (fields.size() != t.header.size())
        throw InputError(fmt::format("{}:{}: {} fields where the header has {}", source, number,
                                     fields.size(), t.header.size()));
      t.rows.push_back(std::move(fields));
    }
    if (t.header.empty()) throw InputError(fmt::format("{}: empty table (expected a header line)", source));
    return t;
  }

  /// Index of a column; InputError naming the table when it is missing.
  [[nodiscard]] size_t column(const std::string& name) const {
    for (size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return k;
    throw InputError(fmt::format("{}: no column '{}'", source.empty() ? "table" : source, name));
  }

  [[nodiscard]] std::string str() const {
    std::string out = fmt::format("{}\n", fmt::join(header, ","));
    for (const auto& r : rows) out += fmt::format("{}\n", fmt::join(r, ","));
    return out;
  }

  std::string source;
};

}  // namespace packwave
