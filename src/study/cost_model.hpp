// The study's cost model: the terms of its expected cost (study/plan.hpp), each
// scale * (N / 4000)^exponent of N grains, read from the table
// study/cost_model.csv that scripts/fit_cost_model.py regenerates from finished
// studies (docs/performance.md, "Cost of a study"). The build embeds the table.
#pragma once

#include <string>
#include <vector>

namespace packwave {

struct CostTerm {
  std::string quantity;  ///< preparation_steps, path_steps, moduli_seconds, pulse_steps, pulse_rate
  std::string key;       ///< a procedure (A_minimised: A with the minimising end game; A_wet: with a liquid),
                         ///< "wet" or "all"
  double scale = 0.0;    ///< at 4000 grains, in the row's unit
  double exponent = 0.0;
  std::string unit;
};

/// The rows of a cost-model table (the CSV of study/cost_model.csv: `#`
/// comment lines, a header, then quantity,key,scale,exponent,unit); InputError
/// naming `source` and the line of a row that is not of that form.
[[nodiscard]] std::vector<CostTerm> parse_cost_model(const std::string& text, const std::string& source);

/// The embedded table's rows.
[[nodiscard]] const std::vector<CostTerm>& cost_model();

/// Whether the embedded table has the term (quantity, key) itself.
[[nodiscard]] bool has_cost_term(const std::string& quantity, const std::string& key);

/// scale (N / 4000)^exponent of the embedded term (quantity, key); a key absent
/// for its quantity falls back to "all". A term missing from the table is a bug
/// of the build (std::logic_error).
[[nodiscard]] double cost_term(const std::string& quantity, const std::string& key, double grains);

}  // namespace packwave
