#include "io/checkpoint.hpp"

#include <fmt/format.h>

#include <sstream>

#include "core/errors.hpp"
#include "core/parse.hpp"
#include "io/atomic_file.hpp"

namespace packwave {

namespace {

namespace fs = std::filesystem;

fs::path legacy_record(const fs::path& dir) { return dir / "checkpoint.txt"; }

long to_long(const std::string& text, const std::string& source, const char* key) {
  if (const auto v = parse_integer(text)) return *v;
  throw InputError(fmt::format("{}: checkpoint entry '{}' is not an integer: '{}'", source, key, text));
}

}  // namespace

fs::path checkpoint_path(const fs::path& dir) { return dir / (std::string("checkpoint") + kStateExtension); }

void save_checkpoint(const fs::path& dir, const Simulation& sim, const PreparationCheckpoint& record) {
  const StateMetadata meta{{"checkpoint.protocol", record.protocol},
                           {"checkpoint.stage", record.stage},
                           {"checkpoint.step", std::to_string(record.step)},
                           {"checkpoint.first_step", std::to_string(record.first_step)},
                           {"checkpoint.evaluations", std::to_string(record.evaluations)}};
  save_state(checkpoint_path(dir), sim, meta);
  std::error_code ignored;
  fs::remove(legacy_record(dir), ignored);
}

std::optional<LoadedCheckpoint> load_checkpoint(const fs::path& dir, int threads,
                                                const StateValidation& validation) {
  const fs::path state = checkpoint_path(dir);
  if (!fs::exists(state)) return std::nullopt;
  StateMetadata meta;
  Simulation sim = load_state(state, threads, validation, &meta);
  PreparationCheckpoint r;
  const std::string source = state.string();
  if (meta.count("checkpoint.protocol")) {
    r.protocol = meta.at("checkpoint.protocol");
    r.stage = meta["checkpoint.stage"];
    r.step = to_long(meta["checkpoint.step"], source, "checkpoint.step");
    r.first_step = to_long(meta["checkpoint.first_step"], source, "checkpoint.first_step");
    if (meta.count("checkpoint.evaluations"))  // written since the minimising end game
      r.evaluations = to_long(meta["checkpoint.evaluations"], source, "checkpoint.evaluations");
  } else if (fs::exists(legacy_record(dir))) {
    // Written by packwave before state files had metadata.
    std::istringstream in(read_file(legacy_record(dir)));
    if (!(in >> r.protocol >> r.stage >> r.step))
      throw InputError(legacy_record(dir).string() +
                       ": malformed checkpoint record (expected '<protocol> <stage 0-2> <step>')");
    if (!(in >> r.first_step)) r.first_step = -1;
  } else {
    return std::nullopt;  // a state without a record is not a checkpoint
  }
  if (r.stage.empty()) throw InputError(source + ": checkpoint record without its stage");
  return LoadedCheckpoint{std::move(sim), r};
}

void remove_checkpoint(const fs::path& dir) {
  std::error_code ignored;
  fs::remove(checkpoint_path(dir), ignored);
  fs::remove(legacy_record(dir), ignored);
}

}  // namespace packwave
