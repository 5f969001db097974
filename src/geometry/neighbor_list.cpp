#include "geometry/neighbor_list.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "core/diagonal_apply.hpp"
#include "core/errors.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace packwave {

namespace {

struct IntVec {
  int x, y, z;
};

}  // namespace

void NeighborList::build(const PeriodicCell& cell, std::span<Vec3> reduced, std::span<const double> radii,
                         double skin) {
  const auto n = static_cast<Index>(reduced.size());
  double r_max = 0.0;
  for (double r : radii) r_max = std::max(r_max, r);
  const double cutoff = 2.0 * r_max + skin;

  if (!(cutoff > 0.0) || !std::isfinite(cutoff))
    throw InputError("neighbour cutoff " + std::to_string(cutoff) +
                     " m (2 R_max + skin) is not a positive length");
  std::array<int, 3> nb{};
  for (int k = 0; k < 3; ++k) {
    const double w = cell.perpendicular_width(k);
    if (!(w >= cutoff) || !std::isfinite(w)) {  // NaN or inf: a degenerate cell
      throw InputError("periodic cell is " + std::to_string(w) + " m wide along cell vector " +
                       std::to_string(k) + ", narrower than one neighbour cutoff (" + std::to_string(cutoff) +
                       " m = 2 R_max + skin): use more grains or a smaller skin");
    }
    // Clamped as a double: w / cutoff may be huge (a corrupted state, found by fuzz_state).
    nb[k] = static_cast<int>(std::clamp(std::floor(w / cutoff), 1.0, 1024.0));
  }
  // At most about 8 bins per grain: a sparse packing (a dilute gas, a cell much
  // larger than its grains; found by fuzz_state) would otherwise ask for up to
  // 1024^3 bins. Fewer bins are wider than the cutoff, which the search allows;
  // the pairs, sorted, are the same. Dense packings have under one bin per grain.
  const double max_bins = 8.0 * double(n) + 27.0;
  while (double(nb[0]) * nb[1] * nb[2] > max_bins) {
    const int k = nb[0] >= nb[1] && nb[0] >= nb[2] ? 0 : (nb[1] >= nb[2] ? 1 : 2);
    nb[k] = std::max(1, nb[k] / 2);
  }

  // Wrap into [0,1), remembering the integer shifts for the history transfer.
  std::vector<IntVec> wraps(static_cast<size_t>(n));
  for (Index g = 0; g < n; ++g) {
    Vec3& s = reduced[g];
    wraps[g] = {wrap_unit(s[0]), wrap_unit(s[1]), wrap_unit(s[2])};
  }

  // Counting sort of grains into bins.
  const int nbins = nb[0] * nb[1] * nb[2];
  std::vector<Index> bin_of(static_cast<size_t>(n));
  std::vector<Index> bin_begin(static_cast<size_t>(nbins) + 1, 0);
  auto bin_coord = [&](double s, int k) { return std::min(static_cast<int>(s * nb[k]), nb[k] - 1); };
  for (Index g = 0; g < n; ++g) {
    const Vec3& s = reduced[g];
    const int b = (bin_coord(s[2], 2) * nb[1] + bin_coord(s[1], 1)) * nb[0] + bin_coord(s[0], 0);
    bin_of[g] = b;
    ++bin_begin[b + 1];
  }
  for (int b = 0; b < nbins; ++b) bin_begin[b + 1] += bin_begin[b];
  std::vector<Index> bin_grains(static_cast<size_t>(n));
  {
    std::vector<Index> fill(bin_begin.begin(), bin_begin.end() - 1);
    for (Index g = 0; g < n; ++g) bin_grains[fill[bin_of[g]]++] = g;
  }

  const Mat3& h = cell.matrix();
  const bool hdiag = is_diagonal(h);  // the distances' bits either way (core/diagonal_apply.hpp)
  const int threads = threads_;
  std::vector<std::vector<NeighborPair>> parts(static_cast<size_t>(threads));

#pragma omp parallel num_threads(threads)
  {
    int t = 0;
#ifdef _OPENMP
    t = omp_get_thread_num();
#endif
    auto& out = parts[t];
    std::vector<NeighborPair> local;
#pragma omp for schedule(static)
    for (Index i = 0; i < n; ++i) {
      local.clear();
      const Vec3& si = reduced[i];
      const int bx = bin_coord(si[0], 0), by = bin_coord(si[1], 1), bz = bin_coord(si[2], 2);
      for (int oz = -1; oz <= 1; ++oz) {
        const int cz = bz + oz;
        const int sz = cz < 0 ? -1 : (cz >= nb[2] ? 1 : 0);
        for (int oy = -1; oy <= 1; ++oy) {
          const int cy = by + oy;
          const int sy = cy < 0 ? -1 : (cy >= nb[1] ? 1 : 0);
          for (int ox = -1; ox <= 1; ++ox) {
            const int cx = bx + ox;
            const int sx = cx < 0 ? -1 : (cx >= nb[0] ? 1 : 0);
            const int b = ((cz - sz * nb[2]) * nb[1] + (cy - sy * nb[1])) * nb[0] + (cx - sx * nb[0]);
            const Vec3 shift(sx, sy, sz);
            for (Index q = bin_begin[b]; q < bin_begin[b + 1]; ++q) {
              const Index j = bin_grains[q];
              if (j <= i) continue;
              const Vec3 d = apply(h, hdiag, reduced[j] + shift - si);
              const double c = radii[i] + radii[j] + skin;
              if (d.squaredNorm() < c * c) {
                local.push_back({i,
                                 j,
                                 {static_cast<std::int8_t>(sx), static_cast<std::int8_t>(sy),
                                  static_cast<std::int8_t>(sz)}});
              }
            }
          }
        }
      }
      // With fewer than 3 bins along an axis, offsets -1, 0, +1 may reach the same
      // bin, but always with different shifts: each (j, image) is found once.
      // Sorting gives the canonical (i, j, n) order.
      std::sort(local.begin(), local.end());
      out.insert(out.end(), local.begin(), local.end());
    }
  }

  std::vector<NeighborPair> fresh;
  {
    size_t total = 0;
    for (const auto& p : parts) total += p.size();
    fresh.reserve(total);
    for (const auto& p : parts) fresh.insert(fresh.end(), p.begin(), p.end());
  }

  // Map each new pair to the same physical pair of the old list. A grain wrapped
  // by w changes the image of its pairs: old shift = new shift - (w_j - w_i).
  previous_.assign(fresh.size(), -1);
  if (built_ && static_cast<Index>(pair_begin_by_i_.size()) == n + 1) {
#pragma omp parallel for schedule(static) num_threads(threads_)
    for (size_t p = 0; p < fresh.size(); ++p) {
      const NeighborPair& np = fresh[p];
      const IntVec& wi = wraps[np.i];
      const IntVec& wj = wraps[np.j];
      const ImageShift old_shift{static_cast<std::int8_t>(np.shift.x - (wj.x - wi.x)),
                                 static_cast<std::int8_t>(np.shift.y - (wj.y - wi.y)),
                                 static_cast<std::int8_t>(np.shift.z - (wj.z - wi.z))};
      const NeighborPair key{np.i, np.j, old_shift};
      const auto first = pairs_.begin() + pair_begin_by_i_[np.i];
      const auto last = pairs_.begin() + pair_begin_by_i_[np.i + 1];
      const auto it = std::lower_bound(first, last, key);
      if (it != last && *it == key) previous_[p] = static_cast<Index>(it - pairs_.begin());
    }
  }

  pairs_ = std::move(fresh);
  s_ref_.assign(reduced.begin(), reduced.end());
  h_ref_ = h;
  h_ref_inv_ = cell.inverse();
  skin_ = skin;
  r_max_ = r_max;
  ++builds_;
  built_ = true;
  index_grains(n);
}

void NeighborList::index_grains(Index n) {
  pair_begin_by_i_.assign(static_cast<size_t>(n) + 1, 0);
  for (const auto& p : pairs_) ++pair_begin_by_i_[p.i + 1];
  for (Index g = 0; g < n; ++g) pair_begin_by_i_[g + 1] += pair_begin_by_i_[g];
}

double NeighborList::displacement_limit2(const PeriodicCell& cell, Index grain_count) const {
  if (!built_ || static_cast<size_t>(grain_count) != s_ref_.size()) return -1.0;
  const double eps = (cell.matrix() * h_ref_inv_ - Mat3::Identity()).norm();
  const double budget = skin_ - eps * (2.0 * r_max_ + skin_);
  if (budget <= 0.0) return -1.0;
  return 0.25 * budget * budget;  // (2 delta)^2 < budget^2
}

bool NeighborList::needs_rebuild(const PeriodicCell& cell, std::span<const Vec3> reduced) const {
  const auto n = static_cast<Index>(reduced.size());
  const double limit2 = displacement_limit2(cell, n);
  if (limit2 < 0.0) return true;
  const Mat3& h = cell.matrix();
  int exceed = 0;
#pragma omp parallel for schedule(static) reduction(| : exceed) num_threads(threads_)
  for (Index g = 0; g < n; ++g) {
    if ((h * (reduced[g] - s_ref_[g])).squaredNorm() >= limit2) exceed = 1;
  }
  return exceed != 0;
}

std::size_t NeighborList::memory_bytes() const {
  return pairs_.capacity() * sizeof(NeighborPair) + previous_.capacity() * sizeof(Index) +
         pair_begin_by_i_.capacity() * sizeof(Index) + s_ref_.capacity() * sizeof(Vec3);
}

void NeighborList::restore(Snapshot snap, Index grain_count) {
  pairs_ = std::move(snap.pairs);
  s_ref_ = std::move(snap.reduced_at_build);
  h_ref_ = snap.cell_at_build;
  h_ref_inv_ = h_ref_.inverse();
  skin_ = snap.skin;
  r_max_ = snap.max_radius;
  builds_ = snap.builds;
  built_ = true;
  previous_.clear();
  index_grains(grain_count);
}

std::vector<NeighborPair> all_pairs_within(const PeriodicCell& cell, std::span<const Vec3> reduced,
                                           std::span<const double> radii, double skin) {
  std::vector<NeighborPair> out;
  const auto n = static_cast<Index>(reduced.size());
  const Mat3& h = cell.matrix();
  for (Index i = 0; i < n; ++i) {
    for (Index j = i + 1; j < n; ++j) {
      const double c = radii[i] + radii[j] + skin;
      for (int sz = -2; sz <= 2; ++sz)
        for (int sy = -2; sy <= 2; ++sy)
          for (int sx = -2; sx <= 2; ++sx) {
            const Vec3 d = h * (reduced[j] + Vec3(sx, sy, sz) - reduced[i]);
            if (d.squaredNorm() < c * c)
              out.push_back({i,
                             j,
                             {static_cast<std::int8_t>(sx), static_cast<std::int8_t>(sy),
                              static_cast<std::int8_t>(sz)}});
          }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace packwave
