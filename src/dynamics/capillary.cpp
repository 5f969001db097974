#include "dynamics/capillary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace packwave {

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
  begin_.assign(static_cast<size_t>(n) + 1, 0);
  bridge_pair_.clear();
  for (size_t q = 0; q < pairs.size() && q < bridged.size(); ++q)
    if (bridged[q]) {
      bridge_pair_.push_back(static_cast<Index>(q));
      ++begin_[pairs[q].i + 1];
      ++begin_[pairs[q].j + 1];
    }
  const size_t nb = bridge_pair_.size();
  count_.resize(static_cast<size_t>(n));
  for (Index k = 0; k < n; ++k) count_[k] = begin_[k + 1];
  for (Index k = 0; k < n; ++k) begin_[k + 1] += begin_[k];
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
  entries_.resize(2 * nb);
  for (size_t b = 0; b < nb; ++b) {
    const NeighborPair& pr = pairs[static_cast<size_t>(bridge_pair_[b])];
    const double ri = g.radius[pr.i], rj = g.radius[pr.j];
    volume_[b] = p.grain_liquid(ri) / static_cast<double>(count_[pr.i]) +
                 p.grain_liquid(rj) / static_cast<double>(count_[pr.j]);
    radius_star_[b] = derjaguin_radius(ri, rj);
    bridge_[b] = Bridge{pr.i,     pr.j,
                        pr.shift, pr.shift != ImageShift{},
                        ri + rj,  bridge_shape(p.bridge, fit_, radius_star_[b], volume_[b])};
  }
  // Each grain's bridges as i, then as j (header), in pair order in each part
  // (the order bridge_pair_ has; count_ becomes each grain's next slot).
  second_.resize(static_cast<size_t>(n));
  for (Index k = 0; k < n; ++k) count_[k] = begin_[k];
  for (size_t b = 0; b < nb; ++b) entries_[count_[bridge_[b].i]++] = static_cast<Index>(b);
  for (Index k = 0; k < n; ++k) second_[k] = count_[k];
  for (size_t b = 0; b < nb; ++b) entries_[count_[bridge_[b].j]++] = static_cast<Index>(b);
  on_i_.assign(nb, Vec3::Zero());
  force_.assign(nb, 0.0);
  gap_.assign(nb, 0.0);
  broken_.assign(nb, 0);
  block_stress_.assign(static_cast<size_t>(blocks), Mat3::Zero());
}

void Bridges::add_forces(Index range_begin, Index b0, Index b1, Index block, const Vec3* x, const Mat3& h,
                         Grains& g, const WallSet* walls, Vec3* wall_force) {
  evaluate<true>(range_begin, b0, b1, block, x, h, g.force.data());
  if (walls && wall_bridges_ > 0) evaluate_walls<true>(b0, b1, x, g, *walls, g.force.data(), wall_force);
}

void Bridges::measure(const Vec3* x, const Mat3& h, const Grains& g, const WallSet* walls) {
  const Index n = g.size();
  for (Index b0 = 0, block = 0; b0 < n; b0 += block_size_, ++block) {
    evaluate<false>(0, b0, std::min(n, b0 + block_size_), block, x, h, nullptr);
    if (walls && wall_bridges_ > 0)
      evaluate_walls<false>(b0, std::min(n, b0 + block_size_), x, g, *walls, nullptr, nullptr);
  }
}

template <bool kApply>
void Bridges::evaluate_walls(Index b0, Index b1, const Vec3* x, const Grains& g, const WallSet& walls,
                             Vec3* force, Vec3* wall_force) {
  // Against a wall the Derjaguin radius is 2 R* of the wall's contact law (R*
  // = R: 2 R against a plane, section 14; inside a cylinder its R*, the same
  // approximation as the contact's, dynamics/walls.hpp), the volume the
  // grain's share alone (a wall carries no liquid).
  for (size_t w = 0; w < walls.walls.size(); ++w) {
    const Wall& wall = walls.walls[w];
    const std::vector<std::uint8_t>& bridged = walls.contacts[w].bridged;
    Vec3 reaction = Vec3::Zero();
    for (Index k = b0; k < b1; ++k) {
      if (!bridged[k]) continue;
      const double r = g.radius[k];
      const WallSurfaceGap at = wall_surface_gap(wall, x[k], r);
      const double r_star = wall.shape == WallShape::Plane ? r : cylinder_reduced_radius(r, wall.radius);
      const BridgeShape<double> shape = bridge_shape(params_.bridge, fit_, 2.0 * r_star, wall_share_[k]);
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
void Bridges::evaluate(Index range_begin, Index b0, Index b1, Index block, const Vec3* x, const Mat3& h,
                       Vec3* force) {
  // One bridge's force on i: the same operations wherever it is evaluated.
  auto on_i = [&](const Bridge& br, double& f, double& gap, bool& broken) {
    Vec3 r = x[br.j] - x[br.i];
    if (br.imaged) r += h * br.shift.as_vec();
    const double d = r.norm();
    gap = d - br.radii;
    broken = gap > br.shape.rupture;
    f = broken ? 0.0 : bridge_force(params_.bridge, br.shape, gap);
    return std::pair{Vec3((f / d) * r), r};
  };
  Mat3 stress = Mat3::Zero();
  for (Index k = b0; k < b1; ++k) {
    Vec3 sum = Vec3::Zero();
    for (Index e = begin_[k]; e < second_[k]; ++e) {  // k is i
      const Index nb = entries_[e];
      double f, gap;
      bool broken;
      const auto [pull, r] = on_i(bridge_[nb], f, gap, broken);
      sum += pull;
      on_i_[nb] = pull;
      force_[nb] = f;
      gap_[nb] = gap;
      broken_[nb] = broken ? 1 : 0;
      stress.noalias() -= pull * r.transpose();  // f_j (x) r_ij, f_j = -on_i
    }
    for (Index e = second_[k]; e < begin_[k + 1]; ++e) {  // k is j
      const Index nb = entries_[e];
      const Bridge& br = bridge_[nb];
      if (br.i >= range_begin) {
        sum -= on_i_[nb];
      } else {
        double f, gap;
        bool broken;
        sum -= on_i(br, f, gap, broken).first;
      }
    }
    if constexpr (kApply) force[k] += sum;
  }
  block_stress_[static_cast<size_t>(block)] = stress;
}

bool Bridges::update(std::span<const std::uint8_t> touching, std::vector<std::uint8_t>& bridged,
                     WallSet* walls) {
  bool changed = false;
  for (size_t w = 0; walls && w < walls->contacts.size(); ++w) {
    WallContacts& c = walls->contacts[w];
    for (size_t k = 0; k < c.bridged.size(); ++k) {
      if (c.bridged[k] && w < wall_broken_.size() && k < wall_broken_[w].size() && wall_broken_[w][k]) {
        c.bridged[k] = 0;
        ++ruptured_;
        changed = true;
      } else if (!c.bridged[k] && c.touching[k]) {
        c.bridged[k] = 1;
        ++formed_;
        changed = true;
      }
    }
  }
  for (size_t b = 0; b < broken_.size(); ++b)
    if (broken_[b]) {
      bridged[static_cast<size_t>(bridge_pair_[b])] = 0;
      ++ruptured_;
      changed = true;
    }
  const size_t np = std::min(touching.size(), bridged.size());
  for (size_t q = 0; q < np; ++q)
    if (touching[q] && !bridged[q]) {
      bridged[q] = 1;
      ++formed_;
      changed = true;
    }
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
  return begin_.capacity() * sizeof(Index) + entries_.capacity() * sizeof(Index) +
         bridge_.capacity() * sizeof(Bridge) + (count_.capacity() + second_.capacity()) * sizeof(Index) +
         on_i_.capacity() * sizeof(Vec3) + bridge_pair_.capacity() * sizeof(Index) +
         (volume_.capacity() + force_.capacity() + gap_.capacity() + radius_star_.capacity()) *
             sizeof(double) +
         broken_.capacity() + block_stress_.capacity() * sizeof(Mat3);
}

}  // namespace packwave
