// Verlet neighbour list built from linked cells in reduced coordinates.
//
// Pairs (i < j, image n) are kept when |r_ij| < R_i + R_j + skin, where
// r_ij = H (s_j + n - s_i). The image shift n is stored with the pair, so the
// geometry stays exact however the cell is sheared (see periodic_cell.hpp).
//
// Bins: along cell vector k there are nb_k = floor(w_k / c) bins, w_k the
// perpendicular width and c = 2 R_max + skin the largest cutoff. A pair within
// the cutoff differs in reduced coordinate k by at most c / w_k <= 1 / nb_k,
// because the k-th row of H^-1 has norm 1 / w_k; so the 27 neighbouring bins
// hold every candidate, for any H.
//
// Rebuild criterion (exact bound, checked every step): with delta the largest
// non-affine displacement H (s - s_ref) since the build and eps the
// Frobenius norm of H H_ref^-1 - I,
//     2 delta + eps (2 R_max + skin) >= skin  =>  rebuild,
// because a pair farther than R_i + R_j + skin at the build can only have come
// within contact by moving its two grains or by the affine deformation of its
// branch vector.
//
// Pairs are sorted by (i, j, n), so the order in which the force pass adds up
// the forces on a grain depends neither on the thread count nor on how the
// bins were traversed.
#pragma once

#include <span>
#include <vector>

#include "core/types.hpp"
#include "geometry/periodic_cell.hpp"

namespace packwave {

struct NeighborPair {
  Index i = 0;
  Index j = 0;
  ImageShift shift;
  friend auto operator<=>(const NeighborPair&, const NeighborPair&) = default;
};

class NeighborList {
 public:
  /// Build (or rebuild) the list. Wraps `reduced` into [0,1) in place.
  /// If a previous list existed, `previous_index()` afterwards maps each new
  /// pair to the index of the same (i, j, image) pair in the old list, or -1,
  /// so that the caller can carry contact history across rebuilds and wrapping.
  /// Throws InputError when the cell is narrower than one cutoff.
  void build(const PeriodicCell& cell, std::span<Vec3> reduced, std::span<const double> radii, double skin);

  [[nodiscard]] bool needs_rebuild(const PeriodicCell& cell, std::span<const Vec3> reduced) const;
  /// The bound of the rebuild criterion for `grain_count` grains in this cell:
  /// rebuild when some |H (s - s_ref)|^2 >= the value returned; negative when
  /// the list must be rebuilt whatever the grains did (not built, other grain
  /// count, or a cell deformed past the skin).
  [[nodiscard]] double displacement_limit2(const PeriodicCell& cell, Index grain_count) const;
  /// Reduced positions at the last build (s_ref).
  [[nodiscard]] std::span<const Vec3> reference_positions() const { return s_ref_; }

  [[nodiscard]] std::span<const NeighborPair> pairs() const { return pairs_; }
  [[nodiscard]] std::span<const Index> previous_index() const { return previous_; }
  [[nodiscard]] bool empty() const { return built_ == false; }
  /// OpenMP threads used by build() and needs_rebuild().
  void set_threads(int threads) { threads_ = threads < 1 ? 1 : threads; }
  [[nodiscard]] double skin() const { return skin_; }
  [[nodiscard]] const Mat3& cell_at_build() const { return h_ref_; }
  [[nodiscard]] double max_radius() const { return r_max_; }
  [[nodiscard]] long builds() const { return builds_; }
  /// Bytes held by the list's arrays (capacity, not size).
  [[nodiscard]] std::size_t memory_bytes() const;

  // Serialisation support (state files): the list is part of the state so that a
  // resumed run rebuilds at exactly the same steps as an uninterrupted one. A
  // writer reads it through pairs(), reference_positions(), cell_at_build(),
  // skin(), max_radius() and builds(); a reader gives it back whole.
  struct Snapshot {
    std::vector<NeighborPair> pairs;
    std::vector<Vec3> reduced_at_build;
    Mat3 cell_at_build;
    double skin = 0.0;
    double max_radius = 0.0;
    long builds = 0;
  };
  void restore(Snapshot snap, Index grain_count);

 private:
  void index_grains(Index grain_count);

  std::vector<NeighborPair> pairs_;
  std::vector<Index> previous_;
  std::vector<Index> pair_begin_by_i_;  // CSR of pairs by first grain
  std::vector<Vec3> s_ref_;
  Mat3 h_ref_ = Mat3::Identity();
  Mat3 h_ref_inv_ = Mat3::Identity();
  double skin_ = 0.0;
  double r_max_ = 0.0;
  long builds_ = 0;
  bool built_ = false;
  int threads_ = 1;
};

/// Reference (oracle) search: every (i < j, image n) with |r_ij| < R_i + R_j + skin,
/// by brute force over all pairs and images n in {-2..2}^3. `reduced` must be
/// wrapped into [0,1). O(N^2): for tests only.
[[nodiscard]] std::vector<NeighborPair> all_pairs_within(const PeriodicCell& cell,
                                                         std::span<const Vec3> reduced,
                                                         std::span<const double> radii, double skin);

}  // namespace packwave
