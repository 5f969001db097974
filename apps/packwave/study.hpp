// `packwave study` (see study.cpp).
#pragma once

#include <string>

namespace packwave::cli {

/// Run (or resume) the study of `file` (the embedded examples/quick.toml when
/// empty) into `output`. `parallel` > 0 overrides study.parallel;
/// `report_only` gathers the tables and the report of what is there without
/// running anything. Returns the exit code.
int cmd_study(const std::string& file, const std::string& output, int parallel, bool report_only, bool json);

}  // namespace packwave::cli
