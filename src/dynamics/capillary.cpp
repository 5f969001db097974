#include "dynamics/capillary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <numbers>

#include "contact/hertz_mindlin.hpp"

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
  // Each wall's bridges with their constants (the wall's shape and the
  // grain's share are fixed until a bridge forms or breaks, and then this
  // runs again): a step evaluates them without the cosine, square and cube
  // roots of bridge_shape (docs/performance.md, "The walls' bridges").
  wall_list_.resize(nw);
  for (size_t w = 0; w < nw; ++w) {
    wall_list_[w].clear();
    const std::vector<std::uint8_t>& on = walls->contacts[w].bridged;
    for (Index k = 0; k < n && static_cast<size_t>(k) < on.size(); ++k)
      if (on[k]) wall_list_[w].push_back({k, wall_shape(walls->walls[w], k, g.radius[k]), false});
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
  // F_0 of each bridged pair: the bridge's force at s <= 0.
  touching_pull_.assign(pairs.size(), 0.0);
  for (size_t b = 0; b < nb; ++b)
    touching_pull_[static_cast<size_t>(bridge_pair_[b])] = bridge_force(p.bridge, shape_[b], 0.0);
  // The pairs are sorted by (i, j, n): a grain's bridges as i are
  // first_as_i_[k] .. first_as_i_[k + 1], ascending. Its bridges as j, in
  // pair order too (count_ becomes each grain's next slot).
  for (Index k = 0; k < n; ++k) count_[k] = first_as_j_[k];
  for (size_t b = 0; b < nb; ++b) as_j_[count_[bridge_[b].j]++] = {static_cast<Index>(b), bridge_[b].i};
  radii_.resize(nb);
  for (size_t b = 0; b < nb; ++b) {
    const NeighborPair& pr = pairs[static_cast<size_t>(bridge_pair_[b])];
    radii_[b] = g.radius[pr.i] + g.radius[pr.j];
  }
  sum_.assign(static_cast<size_t>(n), Vec3::Zero());
  broken_.assign(nb, 0);
  block_stress_.assign(static_cast<size_t>(blocks), Mat3::Zero());
}

void Bridges::add_forces(Index range_begin, Index range_end, Index b0, Index b1, Index block, const Vec3* x,
                         const Mat3& h, const std::uint8_t* touching, Grains& g, const WallSet* walls,
                         Vec3* wall_force) {
  evaluate(range_begin, range_end, b0, b1, block, x, h, touching, g.force.data());
  if (walls && wall_bridges_ > 0) evaluate_walls(b0, b1, x, g, *walls, g.force.data(), wall_force);
}

BridgeShape<double> Bridges::wall_shape(const Wall& wall, Index k, double r) const {
  // Against a wall the Derjaguin radius is 2 R* of the wall's contact law (R*
  // = R: 2 R against a plane, section 14; inside a cylinder its R*, the same
  // approximation as the contact's, dynamics/walls.hpp).
  const double r_star = wall.shape == WallShape::Plane ? r : cylinder_reduced_radius(r, wall.radius);
  return bridge_shape(params_.bridge, fit_, 2.0 * r_star, wall_share_[static_cast<size_t>(k)]);
}

void Bridges::evaluate_walls(Index b0, Index b1, const Vec3* x, const Grains& g, const WallSet& walls,
                             Vec3* force, Vec3* wall_force) {
  for (size_t w = 0; w < walls.walls.size() && w < wall_list_.size(); ++w) {
    const Wall& wall = walls.walls[w];
    Vec3 reaction = Vec3::Zero();
    std::vector<WallBridge>& list = wall_list_[w];
    auto e = std::lower_bound(list.begin(), list.end(), b0,
                              [](const WallBridge& wb, Index k) { return wb.grain < k; });
    for (; e != list.end() && e->grain < b1; ++e) {
      const Index k = e->grain;
      const BridgeShape<double>& shape = e->shape;
      const WallSurfaceGap at = wall_surface_gap(wall, x[k], g.radius[k]);
      const bool broken = at.gap > shape.rupture;
      const double f = broken ? 0.0 : bridge_force(params_.bridge, shape, at.gap);
      e->broken = broken;
      force[k] += f * at.toward;
      reaction -= f * at.toward;
    }
    if (wall_force) wall_force[w] += reaction;
  }
}

void Bridges::evaluate(Index range_begin, Index range_end, Index b0, Index b1, Index block, const Vec3* x,
                       const Mat3& h, const std::uint8_t* touched, Vec3* force) {
  const LiquidBridgeParams law = params_.bridge;  // a local copy: no aliasing with the outputs
  const Index lo = first_as_i_[b0], hi = first_as_i_[b1];
  // What the loops read and write, through local pointers: their stores may
  // alias any member, and through the members the compiler read every
  // pointer again after each store (as in the force pass).
  const Bridge* const bridge = bridge_.data();
  const Index* const bridge_pair = bridge_pair_.data();
  const double* const radii = radii_.data();
  const BridgeShape<double>* const shapes = shape_.data();
  Vec3* const sum = sum_.data();
  const Index* const first_as_j = first_as_j_.data();
  const AsJ* const as_j = as_j_.data();
  // The range's first block: the bridges apart whose first grain an earlier
  // range holds (another thread may not have reached it) are evaluated again,
  // alone, for their second grain: the same operations on the same positions,
  // and the pass's touching test on the same r_ij (those that touch are the
  // pass's cross pairs'). They come first in each grain's pair order.
  if (b0 == range_begin && range_begin > 0)
    for (Index k = range_begin; k < range_end; ++k)
      for (Index e = first_as_j[k]; e < first_as_j[k + 1] && as_j[e].i < range_begin; ++e) {
        const Index nb = as_j[e].bridge;
        const Bridge& br = bridge[nb];
        const Vec3 r = branch_vector(x, br.i, br.j, br.imaged, br.shift, h);
        if (touching(r, radii[nb])) continue;
        const Pull<double> p = pull_on_i(law, Vec3T<double>{r.x(), r.y(), r.z()}, radii[nb], shape_[nb]);
        sum[k] -= Vec3(p.on_i.x, p.on_i.y, p.on_i.z);
      }
  std::uint8_t* const broken_out = broken_.data();
  // The block's bridges apart, compacted in this thread's scratch (each
  // index written, the count advanced past those apart: no branch on the
  // outcome), then their branch vectors side by side (padded with the last
  // one), then the law on kLanes of them at a time, their constants gathered
  // by index (the lanes load what the loop before stored long before: a
  // gather of lanes through the stack stalls on every load).
  const size_t all = static_cast<size_t>(hi - lo);
  // The force on i of each, this pass [N], as lanes (whole lanes stored: the
  // sums' scalar loads of it are forwarded from them; rows of three scalar
  // stores read back as a vector were not, and stalled).
  thread_local std::vector<double> rs;
  thread_local std::vector<Index> apart;
  const size_t room = (all + kLanes - 1) / kLanes * kLanes + kLanes;
  rs.resize(6 * room);
  apart.resize(room);
  double* const rx = rs.data();
  double* const ry = rx + room;
  double* const rz = ry + room;
  double* const onx = rz + room;
  double* const ony = onx + room;
  double* const onz = ony + room;
  Index* const idx = apart.data();
  size_t m = 0;
  for (Index b = lo; b < hi; ++b) {
    idx[m] = b;
    m += touched[bridge_pair[b]] ? 0 : 1;
  }
  for (size_t q = 0; q < m; ++q) {
    const Bridge& br = bridge[idx[q]];
    const Vec3 r = branch_vector(x, br.i, br.j, br.imaged, br.shift, h);
    rx[q] = r.x(), ry[q] = r.y(), rz[q] = r.z();
  }
  const size_t padded = (m + kLanes - 1) / kLanes * kLanes;
  for (size_t q = m; q < padded; ++q)
    idx[q] = idx[m - 1], rx[q] = rx[m - 1], ry[q] = ry[m - 1], rz[q] = rz[m - 1];
  auto load = [](const double* at) {
    Lanes v;
    std::memcpy(&v, at, sizeof v);
    return v;
  };
  // A constant of kLanes bridges from their shapes (`field`: a member of BridgeShape).
  auto gather = [shapes](double BridgeShape<double>::*field, const Index* at) {
    Lanes v;
    for (int l = 0; l < kLanes; ++l) v[l] = shapes[at[l]].*field;
    return v;
  };
  // The stress of a central force, f_j (x) r_ij = -(F / |r|) r (x) r, is
  // symmetric: its six components, the lower ones mirrored.
  constexpr int kRow[6] = {0, 0, 0, 1, 1, 2}, kCol[6] = {0, 1, 2, 1, 2, 2};
  std::array<Lanes, 6> stress{};
  // The willett law reads no f1..f4 (zeros): its batches load four arrays fewer.
  auto batches = [&]<bool kFit>() __attribute__((always_inline)) {
    for (size_t q = 0; q < m; q += kLanes) {
      const int lanes = static_cast<int>(std::min<size_t>(kLanes, m - q));
      const Index* const at = idx + q;
      const Vec3T<Lanes> r{load(rx + q), load(ry + q), load(rz + q)};
      const Lanes zero = Lanes{} * 0.0;
      using S = BridgeShape<double>;
      const BridgeShape<Lanes> shape{gather(&S::scale, at),
                                     gather(&S::inverse_length, at),
                                     gather(&S::rupture, at),
                                     kFit ? gather(&S::f1, at) : zero,
                                     kFit ? gather(&S::f2, at) : zero,
                                     kFit ? gather(&S::f3, at) : zero,
                                     kFit ? gather(&S::f4, at) : zero};
      Lanes radius_sum;
      for (int l = 0; l < kLanes; ++l) radius_sum[l] = radii[at[l]];
      const Pull<Lanes> p = pull_on_i(law, r, radius_sum, shape);
      const LaneMask broken = p.gap > shape.rupture;
      // The force on i, for the sums below (the spare lanes' are never read).
      std::memcpy(onx + q, &p.on_i.x, sizeof(Lanes));
      std::memcpy(ony + q, &p.on_i.y, sizeof(Lanes));
      std::memcpy(onz + q, &p.on_i.z, sizeof(Lanes));
      for (int l = 0; l < lanes; ++l) broken_out[at[l]] = broken[l] != 0 ? 1 : 0;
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
  // Each grain's sum, in pair order: its bridges apart as j (earlier pairs,
  // each added to the second grain's sum by its first grain's block, here in
  // pair order; a second grain of a later range takes its share there,
  // above), then its bridges apart as i, consecutive in the compacted list.
  // Then the sum joins the grain's force, and is zeroed for the next pass.
  // (Both over the compacted list, without a branch on a grain's count.)
  for (size_t q = 0; q < m; ++q) {
    const Index j = bridge[idx[q]].j;
    if (j < range_end) sum[j] -= Vec3(onx[q], ony[q], onz[q]);
  }
  for (size_t q = 0; q < m; ++q) sum[bridge[idx[q]].i] += Vec3(onx[q], ony[q], onz[q]);
  for (Index k = b0; k < b1; ++k) {
    force[k] += sum[k];
    sum[k].setZero();
  }
}

bool Bridges::update(std::span<const std::uint8_t> touching, std::vector<std::uint8_t>& bridged,
                     WallSet* walls) {
  bool changed = false;
  for (size_t w = 0; walls && w < walls->contacts.size(); ++w) {
    WallContacts& c = walls->contacts[w];
    if (w < wall_list_.size())
      for (const WallBridge& e : wall_list_[w]) {
        const auto k = static_cast<size_t>(e.grain);
        if (!e.broken || k >= c.bridged.size() || !c.bridged[k]) continue;
        c.bridged[k] = 0;
        ++ruptured_;
        changed = true;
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

BridgeSummary Bridges::summary(double volume, const std::function<Vec3(Index pair)>& branch) const {
  BridgeSummary s;
  s.bridges = count();
  s.wall_bridges = wall_bridges_;
  s.liquid = liquid_;
  s.liquid_on_grains = liquid_on_grains_;
  s.formed = formed_;
  s.ruptured = ruptured_;
  s.lost = lost_;
  double sum = 0.0;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  Mat3 stress = Mat3::Zero();
  for (size_t b = 0; b < bridge_pair_.size(); ++b) {
    // The pass's pull of each bridge, touching or apart (the same function).
    const Vec3 r = branch(bridge_pair_[b]);
    const Pull<double> p =
        pull_on_i(params_.bridge, Vec3T<double>{r.x(), r.y(), r.z()}, radii_[b], shape_[b]);
    if (p.gap > 0.0) ++s.separated;
    sum += p.force;
    stress -= Vec3(p.on_i.x, p.on_i.y, p.on_i.z) * r.transpose();  // f_j (x) r_ij, f_j = -f_i
    s.liquid_in_bridges += volume_[b];
    const double v_star = volume_[b] / (radius_star_[b] * radius_star_[b] * radius_star_[b]);
    lo = std::min(lo, v_star);
    hi = std::max(hi, v_star);
  }
  s.stress = stress / volume;
  s.liquid_in_bridges += liquid_in_wall_bridges_;  // each grain's share in its bridges to the walls
  if (s.bridges > 0) {
    s.mean_force = sum / static_cast<double>(s.bridges);
    s.smallest_volume_star = lo;
    s.largest_volume_star = hi;
  }
  return s;
}

std::size_t Bridges::memory_bytes() const {
  std::size_t wall_list_bytes = 0;
  for (const std::vector<WallBridge>& l : wall_list_) wall_list_bytes += l.capacity() * sizeof(WallBridge);
  return (first_as_i_.capacity() + first_as_j_.capacity()) * sizeof(Index) + as_j_.capacity() * sizeof(AsJ) +
         bridge_.capacity() * sizeof(Bridge) + shape_.capacity() * sizeof(BridgeShape<double>) +
         count_.capacity() * sizeof(Index) + radii_.capacity() * sizeof(double) +
         sum_.capacity() * sizeof(Vec3) + bridge_pair_.capacity() * sizeof(Index) +
         (touching_pull_.capacity() + volume_.capacity() + radius_star_.capacity()) * sizeof(double) +
         broken_.capacity() + block_stress_.capacity() * sizeof(Mat3) + wall_list_bytes;
}

}  // namespace packwave
