#include "study/cost_model.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/errors.hpp"
#include "core/parse.hpp"
#include "study/cost_model_table.hpp"

namespace packwave {

std::vector<CostTerm> parse_cost_model(const std::string& text, const std::string& source) {
  std::vector<CostTerm> terms;
  std::istringstream in(text);
  std::string line;
  bool header = true;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      if (line.rfind("quantity,key,scale,exponent", 0) != 0)
        throw InputError(
            fmt::format("{}:{}: expects the header quantity,key,scale,exponent,unit", source, number));
      header = false;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string item; f.size() < 4 && std::getline(ss, item, ',');) f.push_back(item);
    std::string unit;
    std::getline(ss, unit);
    const auto scale = f.size() == 4 ? parse_real(f[2]) : std::nullopt;
    const auto exponent = f.size() == 4 ? parse_real(f[3]) : std::nullopt;
    if (!scale || !exponent || !(*scale > 0.0) || !std::isfinite(*scale) || !std::isfinite(*exponent))
      throw InputError(fmt::format(
          "{}:{}: expects quantity,key,scale,exponent,unit with a scale > 0 and a finite exponent", source,
          number));
    terms.push_back({f[0], f[1], *scale, *exponent, unit});
  }
  return terms;
}

const std::vector<CostTerm>& cost_model() {
  static const std::vector<CostTerm> terms = parse_cost_model(embedded_cost_model(), "study/cost_model.csv");
  return terms;
}

bool has_cost_term(const std::string& quantity, const std::string& key) {
  for (const CostTerm& t : cost_model())
    if (t.quantity == quantity && t.key == key) return true;
  return false;
}

double cost_term(const std::string& quantity, const std::string& key, double grains) {
  const CostTerm* found = nullptr;
  for (const CostTerm& t : cost_model())
    if (t.quantity == quantity && (t.key == key || (!found && t.key == "all"))) found = &t;
  if (!found) throw std::logic_error("study/cost_model.csv has no term " + quantity + " " + key);
  return found->scale * std::pow(grains / 4000.0, found->exponent);
}

}  // namespace packwave
