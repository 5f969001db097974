// How a use case names its arguments in messages: the same check serves both
// front doors, each seeing its own spelling (the CLI's `--axial-strain`, the
// Python package's `axial_strain`), so the rules and their words are written
// once (docs/cli.md's exit code 2: the message begins with the option).
#pragma once

#include <string>
#include <string_view>

namespace packwave::session {

enum class ArgumentStyle { Cli, Python };

/// `name` (snake_case) as `style` spells it: "--axial-strain" or "axial_strain".
[[nodiscard]] inline std::string argument_name(std::string_view name, ArgumentStyle style) {
  std::string out(name);
  if (style == ArgumentStyle::Python) return out;
  for (char& c : out)
    if (c == '_') c = '-';
  return "--" + out;
}

}  // namespace packwave::session
