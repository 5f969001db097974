// The tables of a study: table.csv (every sample's path rows, prefixed by
// procedure and seed), summary.csv (mean and sample standard deviation over
// the samples of each procedure and point of the path) and the merged overlay
// of laboratory data (lab_data.csv).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/csv_table.hpp"
#include "study/plan.hpp"

namespace packwave {

/// table.csv of the reported samples of `plan` that have a path table; the
/// state column becomes a path relative to the study directory.
[[nodiscard]] CsvTable gather_table(const StudyPlan& plan);

/// The columns summarised by summarise() (each gives <name>_mean and <name>_std).
[[nodiscard]] const std::vector<std::string>& summary_columns();

/// summary.csv: per (procedure, index, branch), over the rows in equilibrium;
/// the moduli columns over the rows whose moduli are ok.
[[nodiscard]] CsvTable summarise(const CsvTable& table);

/// The overlay files (columns source,sample,pressure,V_P,V_S; '#' lines are
/// comments) validated and merged; InputError naming the file, the row and the
/// column otherwise.
[[nodiscard]] std::string merged_lab_data(const std::vector<std::string>& files);

}  // namespace packwave
