#include "dynamics/capillary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

namespace packwave {

namespace {

/// One bridge's pull on its first grain at branch vector r (|r| the centres'
/// distance, radii R_i + R_j): for one bridge (double) or kLanes of them
/// (Lanes), the same element-wise operations (contact/lanes.hpp).
template <class T>
struct Pull {
  Vec3T<T> on_i;  // F r / |r| [N]
  T force, gap;   // F [N] (as (F / |r|) |r|), 0 past rupture; s = |r| - R_i - R_j [m]
};
template <class T>
[[gnu::always_inline]] inline Pull<T> pull_on_i(const LiquidBridgeParams& p, const Vec3T<T>& r, T radii,
                                                const BridgeShape<T>& shape) {
  const T d = lane_sqrt(dot(r, r));
  const T gap = d - radii;
  const T f_over_d = bridge_force_over(p, shape, gap, d);  // one division (willett)
  return {f_over_d * r, f_over_d * d, gap};
}

/// r_ij = x_j - x_i (+ h n across the periodic boundary): one expression for
/// the lanes and for a bridge alone.
[[gnu::always_inline]] inline Vec3 branch_vector(const Vec3* x, Index i, Index j, bool imaged,
                                                 const ImageShift& shift, const Mat3& h) {
  Vec3 r = x[j] - x[i];
  if (imaged) r += h * shift.as_vec();
  return r;
}

/// f(q) for every q < n with a[q] set and b[q] (b null: nothing) clear, in
/// ascending order; the flags are bytes 0 or 1, read eight at a time (a pass
/// changes few of them: the scan is what costs). f may change a[q] and b[q].
template <class F>
void for_each_flag(const std::uint8_t* a, const std::uint8_t* b, size_t n, F&& f) {
  auto one = [&](size_t q) {
    if (a[q] && !(b && b[q])) f(q);
  };
  size_t q = 0;
  for (; q + 8 <= n; q += 8) {
    std::uint64_t wa;
    std::memcpy(&wa, a + q, 8);
    if (b) {
      std::uint64_t wb;
      std::memcpy(&wb, b + q, 8);
      wa &= ~wb;
    }
    if (wa != 0)
      for (size_t k = q; k < q + 8; ++k) one(k);
  }
  for (; q < n; ++q) one(q);
}

}  // namespace

double CapillaryParams::grain_liquid(double radius) const {
  return liquid_content * (4.0 / 3.0) * std::numbers::pi * radius * radius * radius;
}

double CapillaryParams::largest_rupture_distance(double max_radius) const {
  // The largest bridge: two grains of the largest radius with this bridge alone.
  return active() ? bridge.rupture_distance(2.0 * grain_liquid(max_radius)) : 0.0;
}

std::optional<std::string> capillary_error(const CapillaryParams& p) {
  if (!(p.liquid_content >= 0.0 && p.liquid_content <= kPendularLiquidContent))
    return fmt::format(
        "liquid_content must be in [0, {:g}] (the pendular regime of the bridge law: docs/physics.md, "
        "section 14), got {:g}",
        kPendularLiquidContent, p.liquid_content);
  if (!p.active()) return std::nullopt;
  if (!(p.bridge.surface_tension > 0.0 && p.bridge.surface_tension <= 1.0))
    return fmt::format("surface_tension must be in (0, 1] N/m, got {:g}", p.bridge.surface_tension);
  if (!(p.bridge.contact_angle >= 0.0 && p.bridge.contact_angle <= 0.5 * std::numbers::pi))
    return fmt::format("contact_angle must be in [0, 90] degrees, got {:g}",
                       p.bridge.contact_angle * 180.0 / std::numbers::pi);
  return std::nullopt;
}

void Bridges::refresh(const CapillaryParams& p, std::span<const NeighborPair> pairs,
                      std::span<const std::uint8_t> bridged, const Grains& g, Index block_size,
                      const WallSet* walls) {
  params_ = p;
  block_size_ = block_size;
  const Index blocks = (g.size() + block_size - 1) / block_size;
  fit_ = willett_fit(p.bridge.contact_angle);
  const Index n = g.size();
  first_as_i_.assign(static_cast<size_t>(n) + 1, 0);
  first_as_j_.assign(static_cast<size_t>(n) + 1, 0);
  bridge_pair_.clear();
  for (size_t q = 0; q < pairs.size() && q < bridged.size(); ++q)
    if (bridged[q]) {
      bridge_pair_.push_back(static_cast<Index>(q));
      ++first_as_i_[pairs[q].i + 1];
      ++first_as_j_[pairs[q].j + 1];
    }
  const size_t nb = bridge_pair_.size();
  count_.resize(static_cast<size_t>(n));
  for (Index k = 0; k < n; ++k) count_[k] = first_as_i_[k + 1] + first_as_j_[k + 1];
  for (Index k = 0; k < n; ++k) {
    first_as_i_[k + 1] += first_as_i_[k];
    first_as_j_[k + 1] += first_as_j_[k];
  }
  // A grain's bridges to the walls take their share of its liquid too.
  const size_t nw = walls ? walls->contacts.size() : 0;
  wall_bridges_ = 0;
  for (size_t w = 0; w < nw; ++w)
    for (Index k = 0; k < n && static_cast<size_t>(k) < walls->contacts[w].bridged.size(); ++k)
      if (walls->contacts[w].bridged[k]) {
        ++count_[k];
        ++wall_bridges_;
      }
  wall_share_.assign(static_cast<size_t>(n), 0.0);
  liquid_ = 0.0;
  liquid_on_grains_ = 0.0;
  for (Index k = 0; k < n; ++k) {
    const double l = p.grain_liquid(g.radius[k]);
    liquid_ += l;
    if (count_[k] == 0)
      liquid_on_grains_ += l;
    else
      wall_share_[k] = l / static_cast<double>(count_[k]);
  }
  liquid_in_wall_bridges_ = 0.0;
  for (size_t w = 0; w < nw; ++w)
    for (Index k = 0; k < n && static_cast<size_t>(k) < walls->contacts[w].bridged.size(); ++k)
      if (walls->contacts[w].bridged[k]) liquid_in_wall_bridges_ += wall_share_[k];
  // Refreshed whenever a bridge forms or breaks: the arrays keep their memory.
  wall_broken_.resize(nw);
  wall_force_.resize(nw);
  for (size_t w = 0; w < nw; ++w) {
    wall_broken_[w].assign(static_cast<size_t>(n), 0);
    wall_force_[w].assign(static_cast<size_t>(n), 0.0);
  }
  // V_ij = L_i / n_i + L_j / n_j (header), n counting the bridges to the walls.
  volume_.resize(nb);
  radius_star_.resize(nb);
  bridge_.resize(nb);
  shape_.resize(nb);
  as_j_.resize(nb);
  for (size_t b = 0; b < nb; ++b) {
    const NeighborPair& pr = pairs[static_cast<size_t>(bridge_pair_[b])];
    const double ri = g.radius[pr.i], rj = g.radius[pr.j];
    volume_[b] = p.grain_liquid(ri) / static_cast<double>(count_[pr.i]) +
                 p.grain_liquid(rj) / static_cast<double>(count_[pr.j]);
    radius_star_[b] = derjaguin_radius(ri, rj);
    bridge_[b] = Bridge{pr.i, pr.j, pr.shift, pr.shift != ImageShift{}};
    shape_[b] = bridge_shape(p.bridge, fit_, radius_star_[b], volume_[b]);
  }
  // The pairs are sorted by (i, j, n): a grain's bridges as i are
  // first_as_i_[k] .. first_as_i_[k + 1], ascending. Its bridges as j, in
  // pair order too (count_ becomes each grain's next slot).
  for (Index k = 0; k < n; ++k) count_[k] = first_as_j_[k];
  for (size_t b = 0; b < nb; ++b) as_j_[count_[bridge_[b].j]++] = {static_cast<Index>(b), bridge_[b].i};
  // The lanes' arrays, padded so that the last batch's spare lanes read
  // numbers (the last bridge's: never stored nor summed).
  const size_t padded = nb + kLanes;
  for (std::vector<double>* v : {&lane_.radii, &lane_.scale, &lane_.inverse_length, &lane_.rupture, &lane_.f1,
                                 &lane_.f2, &lane_.f3, &lane_.f4})
    v->assign(padded, 0.0);
  sum_.assign(static_cast<size_t>(n), Vec3::Zero());
  on_.assign(padded, Vec3::Zero());
  for (size_t b = 0; b < padded && nb > 0; ++b) {
    const size_t last = std::min(b, nb - 1);
    const NeighborPair& pr = pairs[static_cast<size_t>(bridge_pair_[last])];
    const BridgeShape<double>& shape = shape_[last];
    lane_.radii[b] = g.radius[pr.i] + g.radius[pr.j];
    lane_.scale[b] = shape.scale, lane_.inverse_length[b] = shape.inverse_length;
    lane_.rupture[b] = shape.rupture;
    lane_.f1[b] = shape.f1, lane_.f2[b] = shape.f2, lane_.f3[b] = shape.f3, lane_.f4[b] = shape.f4;
  }
  force_.assign(padded, 0.0);
  gap_.assign(padded, 0.0);
  broken_.assign(nb, 0);
  block_stress_.assign(static_cast<size_t>(blocks), Mat3::Zero());
}

void Bridges::add_forces(Index range_begin, Index range_end, Index b0, Index b1, Index block, const Vec3* x,
                         const Mat3& h, Grains& g, const WallSet* walls, Vec3* wall_force) {
  evaluate<true>(range_begin, range_end, b0, b1, block, x, h, g.force.data());
  if (walls && wall_bridges_ > 0) evaluate_walls<true>(b0, b1, x, g, *walls, g.force.data(), wall_force);
}

void Bridges::measure(const Vec3* x, const Mat3& h, const Grains& g, const WallSet* walls) {
  const Index n = g.size();
  for (Index b0 = 0, block = 0; b0 < n; b0 += block_size_, ++block) {
    evaluate<false>(0, n, b0, std::min(n, b0 + block_size_), block, x, h, nullptr);
    if (walls && wall_bridges_ > 0)
      evaluate_walls<false>(b0, std::min(n, b0 + block_size_), x, g, *walls, nullptr, nullptr);
  }
}

BridgeShape<double> Bridges::wall_shape(const Wall& wall, Index k, double r) const {
  // Against a wall the Derjaguin radius is 2 R* of the wall's contact law (R*
  // = R: 2 R against a plane, section 14; inside a cylinder its R*, the same
  // approximation as the contact's, dynamics/walls.hpp).
  const double r_star = wall.shape == WallShape::Plane ? r : cylinder_reduced_radius(r, wall.radius);
  return bridge_shape(params_.bridge, fit_, 2.0 * r_star, wall_share_[static_cast<size_t>(k)]);
}

template <bool kApply>
void Bridges::evaluate_walls(Index b0, Index b1, const Vec3* x, const Grains& g, const WallSet& walls,
                             Vec3* force, Vec3* wall_force) {
  for (size_t w = 0; w < walls.walls.size(); ++w) {
    const Wall& wall = walls.walls[w];
    const std::vector<std::uint8_t>& bridged = walls.contacts[w].bridged;
    Vec3 reaction = Vec3::Zero();
    for (Index k = b0; k < b1; ++k) {
      if (!bridged[k]) continue;
      const double r = g.radius[k];
      const WallSurfaceGap at = wall_surface_gap(wall, x[k], r);
      const BridgeShape<double> shape = wall_shape(wall, k, r);
      const bool broken = at.gap > shape.rupture;
      const double f = broken ? 0.0 : bridge_force(params_.bridge, shape, at.gap);
      wall_broken_[w][k] = broken ? 1 : 0;
      wall_force_[w][k] = f;
      if constexpr (kApply) {
        force[k] += f * at.toward;
        reaction -= f * at.toward;
      }
    }
    if constexpr (kApply)
      if (wall_force) wall_force[w] += reaction;
  }
}

template <bool kApply>
void Bridges::evaluate(Index range_begin, Index range_end, Index b0, Index b1, Index block, const Vec3* x,
                       const Mat3& h, Vec3* force) {
  const LiquidBridgeParams law = params_.bridge;  // a local copy: no aliasing with the outputs
  const Index lo = first_as_i_[b0], hi = first_as_i_[b1];
  const size_t m = static_cast<size_t>(hi - lo);
  // What the loops read and write, through local pointers: their stores may
  // alias any member, and through the members the compiler read every
  // pointer again after each store (as in the force pass).
  const Bridge* const bridge = bridge_.data();
  const double* const radii = lane_.radii.data();
  const double* const scale = lane_.scale.data();
  const double* const inverse_length = lane_.inverse_length.data();
  const double* const rupture = lane_.rupture.data();
  const double* const f1 = lane_.f1.data();
  const double* const f2 = lane_.f2.data();
  const double* const f3 = lane_.f3.data();
  const double* const f4 = lane_.f4.data();
  Vec3* const sum = sum_.data();
  const Index* const first_as_j = first_as_j_.data();
  const AsJ* const as_j = as_j_.data();
  if constexpr (kApply) {
    // The range's first block: the bridges whose first grain an earlier range
    // holds (another thread may not have reached it) are evaluated again,
    // alone, for their second grain: the same operations on the same
    // positions. They come first in each grain's pair order.
    if (b0 == range_begin && range_begin > 0)
      for (Index k = range_begin; k < range_end; ++k)
        for (Index e = first_as_j[k]; e < first_as_j[k + 1] && as_j[e].i < range_begin; ++e) {
          const Index nb = as_j[e].bridge;
          const Bridge& br = bridge[nb];
          const Vec3 r = branch_vector(x, br.i, br.j, br.imaged, br.shift, h);
          const Pull<double> p = pull_on_i(law, Vec3T<double>{r.x(), r.y(), r.z()}, radii[nb], shape_[nb]);
          sum[k] -= Vec3(p.on_i.x, p.on_i.y, p.on_i.z);
        }
  }
  Vec3* const on = on_.data();
  double* const force_out = force_.data();
  double* const gap_out = gap_.data();
  std::uint8_t* const broken_out = broken_.data();
  // The branch vectors of the bridges whose i the block holds, side by side
  // in this thread's scratch (padded with the last one), then the law on
  // kLanes of them at a time: the lanes load what the first loop stored long
  // before (a gather of lanes through the stack stalls on every load).
  thread_local std::vector<double> rs;
  const size_t padded = (m + kLanes - 1) / kLanes * kLanes;
  rs.resize(3 * padded);
  double* const rx = rs.data();
  double* const ry = rx + padded;
  double* const rz = ry + padded;
  for (size_t q = 0; q < m; ++q) {
    const Bridge& br = bridge[static_cast<size_t>(lo) + q];
    const Vec3 r = branch_vector(x, br.i, br.j, br.imaged, br.shift, h);
    rx[q] = r.x(), ry[q] = r.y(), rz[q] = r.z();
  }
  for (size_t q = m; q < padded; ++q) rx[q] = rx[m - 1], ry[q] = ry[m - 1], rz[q] = rz[m - 1];
  auto load = [](const double* at) {
    Lanes v;
    std::memcpy(&v, at, sizeof v);
    return v;
  };
  auto store = [](double* at, Lanes v, int lanes) {
    if (lanes == kLanes)
      std::memcpy(at, &v, sizeof v);
    else
      for (int l = 0; l < lanes; ++l) at[l] = v[l];
  };
  // The stress of a central force, f_j (x) r_ij = -(F / |r|) r (x) r, is
  // symmetric: its six components, the lower ones mirrored.
  constexpr int kRow[6] = {0, 0, 0, 1, 1, 2}, kCol[6] = {0, 1, 2, 1, 2, 2};
  std::array<Lanes, 6> stress{};
  // The willett law reads no f1..f4 (zeros): its batches load four arrays fewer.
  auto batches = [&]<bool kFit>() __attribute__((always_inline)) {
    for (size_t q = 0; q < m; q += kLanes) {
      const size_t b = static_cast<size_t>(lo) + q;
      const int lanes = static_cast<int>(std::min<size_t>(kLanes, m - q));
      const Vec3T<Lanes> r{load(rx + q), load(ry + q), load(rz + q)};
      // The spare lanes of the last batch read the next bridges' constants (the
      // arrays are padded): their results are neither stored nor summed.
      const Lanes zero = Lanes{} * 0.0;
      const BridgeShape<Lanes> shape{load(scale + b),
                                     load(inverse_length + b),
                                     load(rupture + b),
                                     kFit ? load(f1 + b) : zero,
                                     kFit ? load(f2 + b) : zero,
                                     kFit ? load(f3 + b) : zero,
                                     kFit ? load(f4 + b) : zero};
      const Pull<Lanes> p = pull_on_i(law, r, load(radii + b), shape);
      const LaneMask broken = p.gap > shape.rupture;
      // The force on i, one row per bridge, for the sums below.
      for (int l = 0; l < lanes; ++l)
        on[b + static_cast<size_t>(l)] = Vec3(p.on_i.x[l], p.on_i.y[l], p.on_i.z[l]);
      store(force_out + b, p.force, lanes);
      store(gap_out + b, p.gap, lanes);
      for (int l = 0; l < lanes; ++l) broken_out[b + static_cast<size_t>(l)] = broken[l] != 0 ? 1 : 0;
      // Row a, column c; the spare lanes add 0.
      const Lanes* pa[3] = {&p.on_i.x, &p.on_i.y, &p.on_i.z};
      const Lanes* rc[3] = {&r.x, &r.y, &r.z};
      if (lanes == kLanes) {
        for (int e = 0; e < 6; ++e) stress[e] -= *pa[kRow[e]] * *rc[kCol[e]];
      } else {
        Lanes valid;
        for (int l = 0; l < kLanes; ++l) valid[l] = l < lanes ? 1.0 : 0.0;
        for (int e = 0; e < 6; ++e) stress[e] -= valid * (*pa[kRow[e]] * *rc[kCol[e]]);
      }
    }
  };
  if (law.law == BridgeLaw::WillettFit)
    batches.template operator()<true>();
  else
    batches.template operator()<false>();
  Mat3 sum_stress;
  for (int e = 0; e < 6; ++e) {
    double v = 0.0;
    for (int l = 0; l < kLanes; ++l) v += stress[e][l];
    sum_stress(kRow[e], kCol[e]) = sum_stress(kCol[e], kRow[e]) = v;
  }
  block_stress_[static_cast<size_t>(block)] = sum_stress;
  if constexpr (!kApply) return;
  // Each grain's sum, in pair order: its bridges as j (earlier pairs, each
  // added to the second grain's sum by its first grain's block, here in
  // pair order; a second grain of a later range takes its share there,
  // above), then its bridges as i, contiguous. Then the sum joins the
  // grain's force, and is zeroed for the next pass.
  for (Index b = lo; b < hi; ++b)
    if (bridge[b].j < range_end) sum[bridge[b].j] -= on[b];
  const Index* const first_as_i = first_as_i_.data();
  for (Index k = b0; k < b1; ++k) {
    Vec3 s = sum[k];
    for (Index b = first_as_i[k]; b < first_as_i[k + 1]; ++b) s += on[b];
    force[k] += s;
    sum[k].setZero();
  }
}

bool Bridges::update(std::span<const std::uint8_t> touching, std::vector<std::uint8_t>& bridged,
                     WallSet* walls) {
  bool changed = false;
  for (size_t w = 0; walls && w < walls->contacts.size(); ++w) {
    WallContacts& c = walls->contacts[w];
    if (w < wall_broken_.size()) {
      const size_t n = std::min(c.bridged.size(), wall_broken_[w].size());
      for_each_flag(wall_broken_[w].data(), nullptr, n, [&](size_t k) {
        if (!c.bridged[k]) return;
        c.bridged[k] = 0;
        ++ruptured_;
        changed = true;
      });
    }
    for_each_flag(c.touching.data(), c.bridged.data(), std::min(c.touching.size(), c.bridged.size()),
                  [&](size_t k) {
                    c.bridged[k] = 1;
                    ++formed_;
                    changed = true;
                  });
  }
  for_each_flag(broken_.data(), nullptr, broken_.size(), [&](size_t b) {
    bridged[static_cast<size_t>(bridge_pair_[b])] = 0;
    ++ruptured_;
    changed = true;
  });
  for_each_flag(touching.data(), bridged.data(), std::min(touching.size(), bridged.size()), [&](size_t q) {
    bridged[q] = 1;
    ++formed_;
    changed = true;
  });
  return changed;
}

Mat3 Bridges::stress(double volume) const {
  Mat3 total = Mat3::Zero();
  for (const Mat3& m : block_stress_) total += m;
  return total / volume;
}

BridgeSummary Bridges::summary(double volume) const {
  BridgeSummary s;
  s.bridges = count();
  s.wall_bridges = wall_bridges_;
  s.stress = stress(volume);
  s.liquid = liquid_;
  s.liquid_on_grains = liquid_on_grains_;
  s.formed = formed_;
  s.ruptured = ruptured_;
  s.lost = lost_;
  double sum = 0.0;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (size_t b = 0; b < bridge_pair_.size(); ++b) {
    if (gap_[b] > 0.0) ++s.separated;
    sum += force_[b];
    s.liquid_in_bridges += volume_[b];
    const double v_star = volume_[b] / (radius_star_[b] * radius_star_[b] * radius_star_[b]);
    lo = std::min(lo, v_star);
    hi = std::max(hi, v_star);
  }
  s.liquid_in_bridges += liquid_in_wall_bridges_;  // each grain's share in its bridges to the walls
  if (s.bridges > 0) {
    s.mean_force = sum / static_cast<double>(s.bridges);
    s.smallest_volume_star = lo;
    s.largest_volume_star = hi;
  }
  return s;
}

std::size_t Bridges::memory_bytes() const {
  return (first_as_i_.capacity() + first_as_j_.capacity()) * sizeof(Index) + as_j_.capacity() * sizeof(AsJ) +
         bridge_.capacity() * sizeof(Bridge) + shape_.capacity() * sizeof(BridgeShape<double>) +
         count_.capacity() * sizeof(Index) +
         (lane_.radii.capacity() + lane_.scale.capacity() + lane_.inverse_length.capacity() +
          lane_.rupture.capacity() + lane_.f1.capacity() + lane_.f2.capacity() + lane_.f3.capacity() +
          lane_.f4.capacity()) *
             sizeof(double) +
         (sum_.capacity() + on_.capacity()) * sizeof(Vec3) + bridge_pair_.capacity() * sizeof(Index) +
         (volume_.capacity() + force_.capacity() + gap_.capacity() + radius_star_.capacity()) *
             sizeof(double) +
         broken_.capacity() + block_stress_.capacity() * sizeof(Mat3);
}

}  // namespace packwave
