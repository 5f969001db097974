#include "io/state_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>

#include "core/errors.hpp"
#include "dynamics/contact_view.hpp"
#include "io/atomic_file.hpp"
#include "io/binary.hpp"
#include "io/state_bridges.hpp"
#include "io/state_entries.hpp"
#include "io/state_walls.hpp"

namespace packwave {

namespace {

using binary::Reader;
using binary::Writer;
using keyed::Entry;
using keyed::entry_of;
using keyed::get_entry;
using keyed::Kind;
using keyed::put_entry;
using keyed::take;
using keyed::text_entry;

constexpr char kMagic[8] = {'P', 'K', 'W', 'S', 'T', 'A', 'T', 'E'};
constexpr std::uint32_t kVersion = 6;
/// Magic, version and payload size.
constexpr std::size_t kHeader = sizeof(kMagic) + sizeof(std::uint32_t) + sizeof(std::uint64_t);
constexpr std::uint64_t kMaxCount = 1ULL << 31;
constexpr const char* kMetaPrefix = "meta.";

/// Everything of a simulation that is a parameter rather than an array.
struct Parameters {
  Material material;
  HertzMindlinParams law;
  IntegrationParams integration;
  CellControl control;
  CapillaryParams capillary;
  std::int64_t step = 0;
  double time = 0.0;
};

/// The one list of the keyed parameters of version 4, for the writer and the
/// reader: adding a parameter of these structs is one line here (or, for the
/// cell law, one line of CellLaw::parameters()).
template <class P, class Visit>
void visit_parameters(P& p, Visit&& v) {
  v("material.diameter", p.material.diameter);
  v("material.young_modulus", p.material.young_modulus);
  v("material.poisson_ratio", p.material.poisson_ratio);
  v("material.density", p.material.density);
  v("contact.plane_strain_modulus", p.law.plane_strain_modulus);
  v("contact.poisson_ratio", p.law.poisson_ratio);
  v("contact.friction", p.law.friction);
  v("contact.damping_ratio", p.law.damping_ratio);
  v("contact.lever_arm", p.law.lever_arm);
  v("contact.tangential_unloading", p.law.tangential_unloading);
  v("integration.time_step", p.integration.time_step);
  v("integration.skin", p.integration.skin);
  v("integration.max_step_displacement", p.integration.max_step_displacement);
  v("integration.free_grain_damping", p.integration.free_grain_damping);
  v("integration.global_damping", p.integration.global_damping);
  v("integration.free_contacts", p.integration.free_contacts);
  v("integration.free_global", p.integration.free_global);
  CellLaw::parameters(p.control.law,
                      [&](auto& m, const ParameterSpec& s) { v(std::string("cell.") + s.name, m); });
  v("capillary.liquid_content", p.capillary.liquid_content);
  v("capillary.surface_tension", p.capillary.bridge.surface_tension);
  v("capillary.contact_angle", p.capillary.bridge.contact_angle);
  v("capillary.law", p.capillary.bridge.law);
  v("drive.mode", p.control.drive.mode);
  v("drive.target_stress", p.control.drive.target_stress);
  v("drive.prescribed_rate", p.control.drive.prescribed_rate);
  v("state.step", p.step);
  v("state.time", p.time);
}

/// Versions 1-3: the parameters by position.
Parameters read_positional(Reader& r, std::uint32_t version) {
  Parameters p;
  Material& m = p.material;
  m.diameter = r.real("material.diameter");
  m.young_modulus = r.real("material.young_modulus");
  m.poisson_ratio = r.real("material.poisson_ratio");
  m.density = r.real("material.density");
  HertzMindlinParams& law = p.law;
  law.plane_strain_modulus = r.real("law.plane_strain_modulus");
  law.poisson_ratio = r.real("law.poisson_ratio");
  law.friction = r.real("law.friction");
  law.damping_ratio = r.real("law.damping_ratio");
  const auto lever = enum_from_integer<LeverArm>(r.get<std::int32_t>("law.lever_arm"));
  if (!lever) throw InputError(r.source() + ": state file has an invalid lever arm");
  law.lever_arm = *lever;
  IntegrationParams& ip = p.integration;
  ip.time_step = r.real("integration.time_step");
  ip.skin = r.real("integration.skin");
  ip.max_step_displacement = r.real("integration.max_step_displacement");
  ip.free_grain_damping = r.real("integration.free_grain_damping");
  ip.global_damping = r.real("integration.global_damping");
  CellDrive& d = p.control.drive;
  CellLaw& c = p.control.law;
  for (auto& mode : d.mode) {
    const auto v = enum_from_integer<AxisControl>(r.get<std::int32_t>("control.mode"));
    if (!v) throw InputError(r.source() + ": state file has an invalid cell control mode");
    mode = *v;
  }
  d.target_stress = r.vec("control.target_stress");
  d.prescribed_rate = r.mat("control.prescribed_rate");
  c.max_inertia_number = r.real("control.max_inertia_number");
  c.mass_factor = r.real("control.mass_factor");
  c.damping_ratio = r.real("control.damping_ratio");
  // Versions 1 and 2: the shape changes were damped like the volume.
  c.deviatoric_damping_ratio = version >= 3 ? r.real("control.deviatoric_damping_ratio") : c.damping_ratio;
  c.reference_pressure = r.real("control.reference_pressure");
  p.step = r.get<std::int64_t>("step");
  p.time = r.real("time");
  return p;
}

/// Version 4: the keyed section, each known key with the struct's default when missing.
Parameters read_keyed(Reader& r, StateMetadata* metadata) {
  std::map<std::string, Entry> entries;
  const auto n = r.count("keyed entries", 1u << 20, 6);
  for (std::uint64_t k = 0; k < n; ++k) {
    std::string key = r.text("entry key");
    entries[key] = get_entry(r);
  }
  Parameters p;
  visit_parameters(p, [&](const std::string& key, auto& value) {
    const auto it = entries.find(key);
    if (it != entries.end()) take(it->second, r.source(), key, value);
  });
  if (metadata)
    for (const auto& [key, e] : entries)
      if (key.rfind(kMetaPrefix, 0) == 0 && e.kind == Kind::Text) (*metadata)[key.substr(5)] = e.text;
  return p;
}

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string encode_state(const Simulation& sim, const StateMetadata& metadata) {
  // The file is written into one buffer of about its final size (header,
  // payload, checksum): no doubling of the buffer and no copy of the payload,
  // so that saving a state costs the engine about its own size once more in
  // memory (docs/performance.md, memory per grain).
  const auto n = static_cast<std::size_t>(sim.grains().size());
  const std::size_t np = sim.neighbors().pairs().size();
  const std::size_t expected = 4096 + 8 * 8 + n * (3 * 8 + 6 * 24) + np * (11 + 32 + 10);
  Writer w;
  w.reserve(expected);
  w.str().append(kMagic, sizeof(kMagic));
  w.put(kVersion);
  w.put(std::uint64_t{0});  // the payload size, written below
  Parameters p{sim.material(),  sim.law(),  sim.integration(), sim.control(),
               sim.capillary(), sim.step(), sim.time()};
  std::vector<std::pair<std::string, Entry>> entries;
  visit_parameters(
      p, [&](const std::string& key, const auto& value) { entries.emplace_back(key, entry_of(value)); });
  for (const auto& [key, text] : metadata) entries.emplace_back(kMetaPrefix + key, text_entry(text));
  w.put(static_cast<std::uint64_t>(entries.size()));
  for (const auto& [key, e] : entries) put_entry(w, key, e);

  w.put(sim.cell().matrix());
  w.put(sim.velocity_gradient());
  w.put(sim.stress());
  const Grains& g = sim.grains();
  w.put_vector(g.radius);
  w.put_vector(g.mass);
  w.put_vector(g.inertia);
  w.put_vector(g.reduced);
  w.put_vector(g.velocity);
  w.put_vector(g.omega);
  w.put_vector(g.force);
  w.put_vector(g.torque);
  const NeighborList& list = sim.neighbors();
  const auto pairs = list.pairs();
  w.put(static_cast<std::uint64_t>(pairs.size()));
  for (const auto& pr : pairs) {
    w.put(pr.i);
    w.put(pr.j);
    w.put(pr.shift.x);
    w.put(pr.shift.y);
    w.put(pr.shift.z);
  }
  const auto s_ref = list.reference_positions();
  w.put(static_cast<std::uint64_t>(s_ref.size()));
  for (const auto& s : s_ref) w.put(s);
  w.put(list.cell_at_build());
  w.put(list.skin());
  w.put(list.max_radius());
  w.put(static_cast<std::int64_t>(list.builds()));
  const ContactTable& table = sim.contacts();
  for (const auto& h : table.history) {
    w.put(h.tangential_force);
    w.put(h.tangential_stiffness);
  }
  for (size_t k = 0; k < pairs.size(); ++k) {
    w.put(k < table.normal_force.size() ? table.normal_force[k] : 0.0);
    w.put(static_cast<std::uint8_t>(k < table.touching.size() ? table.touching[k] : 0));
  }

  put_walls(w, sim.walls());
  put_bridges(w, table.bridged, pairs.size(), sim.walls(), n);

  std::string& out = w.str();
  const std::uint64_t payload_size = out.size() - kHeader;
  std::memcpy(out.data() + sizeof(kMagic) + sizeof(std::uint32_t), &payload_size, sizeof(payload_size));
  w.put(fnv1a64(std::string_view(out).substr(kHeader, payload_size)));
  return std::move(out);
}

Simulation decode_state(std::string_view bytes, const std::string& source, int threads,
                        const StateValidation& validation, StateMetadata* metadata) {
  if (bytes.size() < kHeader || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    throw InputError(source + ": not a packwave state file (expected the 'PKWSTATE' header)");
  Reader head(bytes.substr(sizeof(kMagic)), source);
  const auto version = head.get<std::uint32_t>("version");
  if (version < 1 || version > kVersion)
    throw InputError(fmt::format("{}: state file version {} is not supported (expected 1 to {})", source,
                                 version, kVersion));
  const auto size = head.get<std::uint64_t>("payload size");
  if (bytes.size() != kHeader + size + sizeof(std::uint64_t))
    throw InputError(
        fmt::format("{}: state file is truncated or has trailing bytes ({} bytes, "
                    "expected {})",
                    source, bytes.size(), kHeader + size + sizeof(std::uint64_t)));
  const std::string_view payload = bytes.substr(kHeader, size);
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + kHeader + size, sizeof(stored));
  if (stored != fnv1a64(payload))
    throw InputError(source + ": state file checksum mismatch: the file is corrupted");

  Reader r(payload, source);
  if (metadata) metadata->clear();
  const Parameters p = version >= 4 ? read_keyed(r, metadata) : read_positional(r, version);
  Simulation::Restore saved;
  saved.step = static_cast<long>(p.step);
  saved.time = p.time;
  const Mat3 h = r.mat("cell");
  if (!(h.determinant() > 0.0) || !std::isfinite(h.determinant()))
    throw InputError(source + ": state file cell matrix is not a positive, finite volume");
  saved.velocity_gradient = r.mat("velocity_gradient");
  saved.stress = r.mat("stress");
  Grains g;
  auto reals = [&](std::vector<double>& v, const char* f) {
    v.resize(r.count(f, kMaxCount, sizeof(double)));
    for (auto& x : v) x = r.real(f);
  };
  auto vecs = [&](std::vector<Vec3>& v, const char* f, size_t n) {
    if (r.count(f, kMaxCount, 3 * sizeof(double)) != n)
      throw InputError(fmt::format("{}: state file field '{}' has the wrong length", source, f));
    v.resize(n);
    for (auto& x : v) x = r.vec(f);
  };
  reals(g.radius, "grains.radius");
  const size_t n = g.radius.size();
  if (n == 0) throw InputError(source + ": state file holds no grains");
  reals(g.mass, "grains.mass");
  reals(g.inertia, "grains.inertia");
  if (g.mass.size() != n || g.inertia.size() != n)
    throw InputError(source + ": state file grain arrays have different lengths");
  vecs(g.reduced, "grains.reduced", n);
  // Reduced coordinates lie in [0, 1) after a list rebuild, and drift by less
  // than a skin between rebuilds; far outside is corruption (fuzz_state).
  for (size_t k = 0; k < n; ++k)
    if (!(g.reduced[k].minCoeff() > -1.0 && g.reduced[k].maxCoeff() < 2.0))
      throw InputError(
          fmt::format("{}: state file grain {} has reduced coordinates outside the cell", source, k));
  vecs(g.velocity, "grains.velocity", n);
  vecs(g.omega, "grains.omega", n);
  vecs(g.force, "grains.force", n);
  vecs(g.torque, "grains.torque", n);
  NeighborList::Snapshot snap;
  snap.pairs.resize(r.count("pairs", kMaxCount, 2 * sizeof(Index) + 3));
  for (auto& pr : snap.pairs) {
    pr.i = r.get<Index>("pairs.i");
    pr.j = r.get<Index>("pairs.j");
    pr.shift.x = r.get<std::int8_t>("pairs.shift");
    pr.shift.y = r.get<std::int8_t>("pairs.shift");
    pr.shift.z = r.get<std::int8_t>("pairs.shift");
    if (pr.i < 0 || pr.j <= pr.i || pr.j >= static_cast<Index>(n))
      throw InputError(source + ": state file pair list refers to grains out of range");
  }
  vecs(snap.reduced_at_build, "list.reduced_at_build", n);
  snap.cell_at_build = r.mat("list.cell_at_build");
  snap.skin = r.real("list.skin");
  snap.max_radius = r.real("list.max_radius");
  snap.builds = static_cast<long>(r.get<std::int64_t>("list.builds"));
  ContactTable& table = saved.contacts;
  table.history.resize(snap.pairs.size());
  for (auto& hist : table.history) {
    hist.tangential_force = r.vec("history.tangential_force");
    hist.tangential_stiffness = r.real("history.tangential_stiffness");
  }
  table.normal_force.resize(snap.pairs.size());
  table.touching.resize(snap.pairs.size());
  for (size_t k = 0; k < snap.pairs.size(); ++k) {
    if (version == 1) {
      // F_N = (F_T - f_i) . n, touching when h > 0, from the version-1 force.
      const Vec3 f = r.vec("pair.force_on_i");
      (void)r.vec("pair.torque_i");
      (void)r.vec("pair.torque_j");
      const NeighborPair& pr = snap.pairs[k];
      const Vec3 b = h * (g.reduced[pr.j] + pr.shift.as_vec() - g.reduced[pr.i]);
      const bool touches = touching(b, g.radius[pr.i] + g.radius[pr.j]);
      table.touching[k] = touches ? 1 : 0;
      table.normal_force[k] = touches ? (table.history[k].tangential_force - f).dot(b.normalized()) : 0.0;
    } else {
      table.normal_force[k] = r.real("pair.normal_force");
      const auto t = r.get<std::uint8_t>("pair.touching");
      if (t > 1) throw InputError(source + ": state file has an invalid touching flag");
      table.touching[k] = t;
    }
  }
  if (version >= 5) saved.walls = get_walls(r, n);
  table.bridged.assign(snap.pairs.size(), 0);
  if (version >= 6) get_bridges(r, source, table.bridged, snap.pairs.size(), saved.walls, n);
  if (const auto e = capillary_error(p.capillary))
    throw InputError(fmt::format("{}: state file capillary parameters: {}", source, *e));
  saved.capillary = p.capillary;
  if (!r.at_end()) throw InputError(source + ": state file has unexpected trailing data");
  saved.list = std::move(snap);

  Simulation sim = Simulation::restore(p.material, p.law, PeriodicCell(h), std::move(g), p.integration,
                                       p.control, std::move(saved), threads);
  validate_packing(sim, source, validation);
  return sim;
}

void save_state(const std::filesystem::path& path, const Simulation& sim, const StateMetadata& metadata) {
  write_file_atomically(path, encode_state(sim, metadata));
}

Simulation load_state(const std::filesystem::path& path, int threads, const StateValidation& validation,
                      StateMetadata* metadata) {
  const std::string bytes = read_file(path);
  return decode_state(bytes, path.string(), threads, validation, metadata);
}

}  // namespace packwave
