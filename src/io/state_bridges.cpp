#include "io/state_bridges.hpp"

#include "core/errors.hpp"

namespace packwave {

namespace {

void put_flags(binary::Writer& w, const std::vector<std::uint8_t>& flags, std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) w.put(static_cast<std::uint8_t>(k < flags.size() ? flags[k] : 0));
}

/// `key` names the field for the reader's errors, `label` the flag in ours.
void get_flags(binary::Reader& r, const std::string& source, const char* key, const char* label,
               std::vector<std::uint8_t>& flags, std::size_t count) {
  flags.resize(count);
  for (auto& b : flags) {
    b = r.get<std::uint8_t>(key);
    if (b > 1) throw InputError(source + ": state file has an invalid " + label + " flag");
  }
}

}  // namespace

void put_bridges(binary::Writer& w, const std::vector<std::uint8_t>& bridged, std::size_t pairs,
                 const WallSet& walls, std::size_t grains) {
  put_flags(w, bridged, pairs);
  for (const WallContacts& c : walls.contacts) put_flags(w, c.bridged, grains);
}

void get_bridges(binary::Reader& r, const std::string& source, std::vector<std::uint8_t>& bridged,
                 std::size_t pairs, WallSet& walls, std::size_t grains) {
  get_flags(r, source, "pair.bridged", "bridge", bridged, pairs);
  for (WallContacts& c : walls.contacts)
    get_flags(r, source, "wall.bridged", "wall bridge", c.bridged, grains);
}

}  // namespace packwave
