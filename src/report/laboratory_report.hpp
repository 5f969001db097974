// The laboratory's tables and document (session/laboratory.hpp): one owner
// for laboratory.csv, profiles.csv and the rows of summary.json.
#pragma once

#include <string>
#include <vector>

#include "io/json.hpp"
#include "protocols/laboratory.hpp"

namespace packwave {

/// One step of the laboratory's path as reported.
struct LaboratoryRow {
  int step = 0;
  std::string phase;  ///< "preload" or "path"
  OedometerStep result;
  double wall_seconds = 0.0;
  long particle_steps = 0;
};

[[nodiscard]] Json laboratory_row_json(const LaboratoryRow& row);
/// laboratory.csv of the rows of laboratory_row_json() (header included).
[[nodiscard]] std::string laboratory_csv(const Json& rows);
/// Its header line (no newline): the columns a reader of laboratory.csv finds.
[[nodiscard]] const std::string& laboratory_csv_header();
/// The lines of profiles.csv for one state (`with_header`: the header first).
[[nodiscard]] std::string profile_csv(int step, double target, const std::vector<ProfileSlice>& profile,
                                      bool with_header);
/// The measures of a state as JSON (deposited sample, steps).
[[nodiscard]] Json laboratory_measures_json(const LaboratoryMeasures& m);

}  // namespace packwave
