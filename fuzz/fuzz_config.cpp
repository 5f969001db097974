// libFuzzer target: the TOML configuration reader (config/config.hpp). Any
// input must either parse or throw InputError / InputErrors; anything else
// (another exception, a crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "config/config.hpp"
#include "core/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const packwave::Config c = packwave::parse_config(text, "fuzz.toml");
    (void)packwave::config_toml(c);
  } catch (const packwave::InputErrors&) {
  } catch (const packwave::InputError&) {
  }
  return 0;
}
