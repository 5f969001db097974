#include "io/state_file.hpp"

#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <type_traits>

#include "core/errors.hpp"
#include "io/atomic_file.hpp"

namespace packwave {

namespace {

constexpr char kMagic[8] = {'P', 'K', 'W', 'S', 'T', 'A', 'T', 'E'};
// Version 3 adds the cell's deviatoric damping ratio (versions 1 and 2: equal
// to its damping ratio, the law they were written with). Version 2 keeps, per
// pair, the normal force and the touching flag; version 1 kept the pair's force
// and torques, from which both follow. All three are read.
constexpr std::uint32_t kVersion = 3;
/// Magic, version and payload size.
constexpr std::size_t kHeader = sizeof(kMagic) + sizeof(std::uint32_t) + sizeof(std::uint64_t);

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void put(const Vec3& v) {
    for (int k = 0; k < 3; ++k) put(v[k]);
  }
  void put(const Mat3& m) {
    for (int k = 0; k < 9; ++k) put(m.data()[k]);
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    for (const auto& x : v) put(x);
  }
  std::string& str() { return buf_; }
  void reserve(std::size_t bytes) { buf_.reserve(bytes); }

 private:
  std::string buf_;
};

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& source) : b_(bytes), source_(source) {}
  template <class T>
  T get(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (pos_ + sizeof(T) > b_.size())
      throw InputError(fmt::format("{}: state file truncated while reading '{}' (byte {} of {})",
                                   source_, field, pos_, b_.size()));
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  double real(const char* field) {
    const double v = get<double>(field);
    if (!std::isfinite(v))
      throw InputError(fmt::format("{}: state file holds a non-finite number in '{}'", source_, field));
    return v;
  }
  Vec3 vec(const char* field) { return {real(field), real(field), real(field)}; }
  Mat3 mat(const char* field) {
    Mat3 m;
    for (int k = 0; k < 9; ++k) m.data()[k] = real(field);
    return m;
  }
  /// A count of elements of at least `bytes_each` bytes: checked against the
  /// bytes that remain before anything is allocated (a corrupted count must
  /// not become a huge allocation; found by fuzz/fuzz_state.cpp).
  std::uint64_t count(const char* field, std::uint64_t max, std::uint64_t bytes_each) {
    const auto n = get<std::uint64_t>(field);
    if (n > max)
      throw InputError(fmt::format("{}: state file field '{}' has count {} (at most {} expected)",
                                   source_, field, n, max));
    if (n * bytes_each > b_.size() - pos_)
      throw InputError(fmt::format("{}: state file truncated: field '{}' counts {} elements, more than the {} "
                                   "bytes left hold",
                                   source_, field, n, b_.size() - pos_));
    return n;
  }
  [[nodiscard]] bool at_end() const { return pos_ == b_.size(); }

 private:
  std::string_view b_;
  size_t pos_ = 0;
  const std::string& source_;
};

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string encode_state(const Simulation& sim) {
  // The file is written into one buffer of its final size (header, payload,
  // checksum): no doubling of the buffer and no copy of the payload, so that
  // saving a state costs the engine about its own size once more in memory
  // (docs/performance.md, memory per grain).
  const auto n = static_cast<std::size_t>(sim.grains().size());
  const std::size_t np = sim.neighbors().pairs().size();
  const std::size_t expected = 2048 + 8 * 8 + n * (3 * 8 + 6 * 24) + np * (11 + 32 + 9);
  Writer w;
  w.reserve(expected);
  w.str().append(kMagic, sizeof(kMagic));
  w.put(kVersion);
  w.put(std::uint64_t{0});  // the payload size, written below
  const Material& m = sim.material();
  w.put(m.diameter);
  w.put(m.young_modulus);
  w.put(m.poisson_ratio);
  w.put(m.density);
  const HertzMindlinParams& law = sim.law();
  w.put(law.plane_strain_modulus);
  w.put(law.poisson_ratio);
  w.put(law.friction);
  w.put(law.damping_ratio);
  w.put(static_cast<std::int32_t>(law.lever_arm));
  const IntegrationParams& ip = sim.integration();
  w.put(ip.time_step);
  w.put(ip.skin);
  w.put(ip.max_step_displacement);
  w.put(ip.free_grain_damping);
  w.put(ip.global_damping);
  const CellControl& c = sim.control();
  for (auto mode : c.mode) w.put(static_cast<std::int32_t>(mode));
  w.put(c.target_stress);
  w.put(c.prescribed_rate);
  w.put(c.max_inertia_number);
  w.put(c.mass_factor);
  w.put(c.damping_ratio);
  w.put(c.deviatoric_damping_ratio);
  w.put(c.reference_pressure);
  w.put(static_cast<std::int64_t>(sim.step()));
  w.put(sim.time());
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
  for (const auto& p : pairs) {
    w.put(p.i);
    w.put(p.j);
    w.put(p.shift.x);
    w.put(p.shift.y);
    w.put(p.shift.z);
  }
  const auto s_ref = list.reference_positions();
  w.put(static_cast<std::uint64_t>(s_ref.size()));
  for (const auto& s : s_ref) w.put(s);
  w.put(list.cell_at_build());
  w.put(list.skin());
  w.put(list.max_radius());
  w.put(static_cast<std::int64_t>(list.builds()));
  for (const auto& h : sim.history()) {
    w.put(h.tangential_force);
    w.put(h.tangential_stiffness);
  }
  const PairForces& pf = sim.pair_forces();
  for (size_t p = 0; p < pairs.size(); ++p) {
    w.put(p < pf.normal_force.size() ? pf.normal_force[p] : 0.0);
    w.put(static_cast<std::uint8_t>(p < pf.touching.size() ? pf.touching[p] : 0));
  }

  std::string& out = w.str();
  const std::uint64_t payload_size = out.size() - kHeader;
  std::memcpy(out.data() + sizeof(kMagic) + sizeof(std::uint32_t), &payload_size, sizeof(payload_size));
  w.put(fnv1a64(std::string_view(out).substr(kHeader, payload_size)));
  return std::move(out);
}

Simulation decode_state(std::string_view bytes, const std::string& source, int threads,
                        const StateValidation& validation) {
  if (bytes.size() < kHeader || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    throw InputError(source + ": not a packwave state file (expected the 'PKWSTATE' header)");
  Reader head(bytes.substr(sizeof(kMagic)), source);
  const auto version = head.get<std::uint32_t>("version");
  if (version < 1 || version > kVersion)
    throw InputError(fmt::format("{}: state file version {} is not supported (expected {})", source,
                                 version, kVersion));
  const auto size = head.get<std::uint64_t>("payload size");
  if (bytes.size() != kHeader + size + sizeof(std::uint64_t))
    throw InputError(fmt::format("{}: state file is truncated or has trailing bytes ({} bytes, "
                                 "expected {})",
                                 source, bytes.size(), kHeader + size + sizeof(std::uint64_t)));
  const std::string_view payload = bytes.substr(kHeader, size);
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + kHeader + size, sizeof(stored));
  if (stored != fnv1a64(payload))
    throw InputError(source + ": state file checksum mismatch: the file is corrupted");

  constexpr std::uint64_t kMaxCount = 1ULL << 31;
  Reader r(payload, source);
  Material m;
  m.diameter = r.real("material.diameter");
  m.young_modulus = r.real("material.young_modulus");
  m.poisson_ratio = r.real("material.poisson_ratio");
  m.density = r.real("material.density");
  HertzMindlinParams law;
  law.plane_strain_modulus = r.real("law.plane_strain_modulus");
  law.poisson_ratio = r.real("law.poisson_ratio");
  law.friction = r.real("law.friction");
  law.damping_ratio = r.real("law.damping_ratio");
  const auto lever = r.get<std::int32_t>("law.lever_arm");
  if (lever != 0 && lever != 1) throw InputError(source + ": state file has an invalid lever arm");
  law.lever_arm = static_cast<LeverArm>(lever);
  IntegrationParams ip;
  ip.time_step = r.real("integration.time_step");
  ip.skin = r.real("integration.skin");
  ip.max_step_displacement = r.real("integration.max_step_displacement");
  ip.free_grain_damping = r.real("integration.free_grain_damping");
  ip.global_damping = r.real("integration.global_damping");
  CellControl c;
  for (auto& mode : c.mode) {
    const auto v = r.get<std::int32_t>("control.mode");
    if (v != 0 && v != 1) throw InputError(source + ": state file has an invalid cell control mode");
    mode = static_cast<AxisControl>(v);
  }
  c.target_stress = r.vec("control.target_stress");
  c.prescribed_rate = r.mat("control.prescribed_rate");
  c.max_inertia_number = r.real("control.max_inertia_number");
  c.mass_factor = r.real("control.mass_factor");
  c.damping_ratio = r.real("control.damping_ratio");
  c.deviatoric_damping_ratio = version >= 3 ? r.real("control.deviatoric_damping_ratio") : c.damping_ratio;
  c.reference_pressure = r.real("control.reference_pressure");
  Simulation::Restore saved;
  saved.step = static_cast<long>(r.get<std::int64_t>("step"));
  saved.time = r.real("time");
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
      throw InputError(fmt::format("{}: state file grain {} has reduced coordinates outside the cell", source, k));
  vecs(g.velocity, "grains.velocity", n);
  vecs(g.omega, "grains.omega", n);
  vecs(g.force, "grains.force", n);
  vecs(g.torque, "grains.torque", n);
  NeighborList::Snapshot snap;
  snap.pairs.resize(r.count("pairs", kMaxCount, 2 * sizeof(Index) + 3));
  for (auto& p : snap.pairs) {
    p.i = r.get<Index>("pairs.i");
    p.j = r.get<Index>("pairs.j");
    p.shift.x = r.get<std::int8_t>("pairs.shift");
    p.shift.y = r.get<std::int8_t>("pairs.shift");
    p.shift.z = r.get<std::int8_t>("pairs.shift");
    if (p.i < 0 || p.j <= p.i || p.j >= static_cast<Index>(n))
      throw InputError(source + ": state file pair list refers to grains out of range");
  }
  vecs(snap.reduced_at_build, "list.reduced_at_build", n);
  snap.cell_at_build = r.mat("list.cell_at_build");
  snap.skin = r.real("list.skin");
  snap.max_radius = r.real("list.max_radius");
  snap.builds = static_cast<long>(r.get<std::int64_t>("list.builds"));
  saved.history.resize(snap.pairs.size());
  for (auto& hist : saved.history) {
    hist.tangential_force = r.vec("history.tangential_force");
    hist.tangential_stiffness = r.real("history.tangential_stiffness");
  }
  saved.pair.normal_force.resize(snap.pairs.size());
  saved.pair.touching.resize(snap.pairs.size());
  for (size_t p = 0; p < snap.pairs.size(); ++p) {
    if (version == 1) {
      // F_N = (F_T - f_i) . n, touching when h > 0, from the version-1 force.
      const Vec3 f = r.vec("pair.force_on_i");
      (void)r.vec("pair.torque_i");
      (void)r.vec("pair.torque_j");
      const NeighborPair& pr = snap.pairs[p];
      const Vec3 b = h * (g.reduced[pr.j] + pr.shift.as_vec() - g.reduced[pr.i]);
      const double rsum = g.radius[pr.i] + g.radius[pr.j];
      const bool touching = b.squaredNorm() < rsum * rsum;
      saved.pair.touching[p] = touching ? 1 : 0;
      saved.pair.normal_force[p] = touching ? (saved.history[p].tangential_force - f).dot(b.normalized()) : 0.0;
    } else {
      saved.pair.normal_force[p] = r.real("pair.normal_force");
      const auto t = r.get<std::uint8_t>("pair.touching");
      if (t > 1) throw InputError(source + ": state file has an invalid touching flag");
      saved.pair.touching[p] = t;
    }
  }
  if (!r.at_end()) throw InputError(source + ": state file has unexpected trailing data");
  saved.list = std::move(snap);

  Simulation sim = Simulation::restore(m, law, PeriodicCell(h), std::move(g), ip, c,
                                       std::move(saved), threads);
  validate_packing(sim, source, validation);
  return sim;
}

void validate_packing(const Simulation& sim, const std::string& source,
                      const StateValidation& validation) {
  const Grains& g = sim.grains();
  for (Index k = 0; k < g.size(); ++k) {
    if (!(g.radius[k] > 0.0) || !(g.mass[k] > 0.0) || !(g.inertia[k] > 0.0))
      throw InputError(fmt::format("{}: grain {} has a non-positive radius, mass or inertia "
                                   "(radius {} m, mass {} kg)",
                                   source, k, g.radius[k], g.mass[k]));
  }
  const Material& m = sim.material();
  if (!(m.young_modulus > 0.0) || !(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5) ||
      !(m.density > 0.0) || !(m.diameter > 0.0))
    throw InputError(source + ": material parameters out of range");
  // Overlaps: search all pairs within contact with a fresh list (the stored one
  // might not cover every pair if the file was edited).
  std::vector<Vec3> s(g.reduced.begin(), g.reduced.end());
  NeighborList list;
  list.build(sim.cell(), s, g.radius, 0.0);
  const Mat3& h = sim.cell().matrix();
  for (const auto& p : list.pairs()) {
    const double rsum = g.radius[p.i] + g.radius[p.j];
    const double d = (h * (s[p.j] + p.shift.as_vec() - s[p.i])).norm();
    const double rmin = std::min(g.radius[p.i], g.radius[p.j]);
    if (rsum - d > validation.max_overlap * rmin)
      throw InputError(fmt::format(
          "{}: grains {} and {} overlap by {:.3g} of the smaller radius (at most {} allowed): the "
          "packing is not a sane granular state",
          source, p.i, p.j, (rsum - d) / rmin, validation.max_overlap));
  }
}

void save_state(const std::filesystem::path& path, const Simulation& sim) {
  write_file_atomically(path, encode_state(sim));
}

Simulation load_state(const std::filesystem::path& path, int threads,
                      const StateValidation& validation) {
  const std::string bytes = read_file(path);
  return decode_state(bytes, path.string(), threads, validation);
}

}  // namespace packwave
