// The factories of the commands, one per file of this directory.
#pragma once

#include <memory>

#include "packwave/command.hpp"

namespace packwave::cli {

std::unique_ptr<Command> make_config_command();
std::unique_ptr<Command> make_info_command();
std::unique_ptr<Command> make_run_command();
std::unique_ptr<Command> make_prepare_command();
std::unique_ptr<Command> make_compress_command();
std::unique_ptr<Command> make_moduli_command();
std::unique_ptr<Command> make_study_command();
std::unique_ptr<Command> make_convert_command();
std::unique_ptr<Command> make_pulse_command();
std::unique_ptr<Command> make_laboratory_command();

}  // namespace packwave::cli
