// The force pass's set-up and its parallel region (force_pass.hpp): the
// partition and image table of a pass, the positions x = H s, one range or
// several in one OpenMP region with the step's drift and its one barrier,
// and the stress summed over the blocks; the range passes themselves are
// force_pass.cpp.
#include "dynamics/force_pass.hpp"

#include <omp.h>

#include "core/diagonal_apply.hpp"
#include "dynamics/force_pass_context.hpp"

namespace packwave {

using pass_detail::Branches;

void ForcePass::prepare(const ForcePassInput& in, Grains& grains, ContactTable& table) {
  const auto np = in.pairs.size();
  table.touching.resize(np);
  table.normal_force.resize(np);
  const Index n = grains.size();
  contact_count_.resize(static_cast<size_t>(n));
  if (static_cast<int>(screened_.size()) != threads_ || grains_ != n || rebalance_)
    partition(in.pairs, n, threads_, table.touching);
  refresh_images(in.cell);  // the image table of this pass
  position_.resize(static_cast<size_t>(n));
}

Mat3 ForcePass::stress(double volume) const {
  Mat3 total = Mat3::Zero();
  for (const Mat3& m : block_stress_) total += m;
  return total / volume;
}

Mat3 ForcePass::run(const ForcePassInput& in, Grains& grains, ContactTable& table) {
  const Index n = grains.size();
  // The Cartesian positions x = H s, unless the drift of the integrator has
  // just made them.
  const bool fresh = positions_fresh_ && static_cast<Index>(position_.size()) == n;
  positions_fresh_ = false;
  prepare(in, grains, table);
  const Mat3& h = in.cell;
  const bool hdiag = is_diagonal(h);
  const Context c{in, grains, table, is_diagonal(in.velocity_gradient),
                  Branches{position_.data(), image_.data(), table.image_code.data(), h}};
  if (threads_ == 1) {
    if (!fresh)
      for (Index k = 0; k < n; ++k) position_[k] = apply(h, hdiag, grains.reduced[k]);
    range_pass(c, 0);  // one range: no cross pairs
  } else {
    // Work is divided by thread range, not by the threads the runtime grants:
    // with fewer threads, one thread runs several ranges.
#pragma omp parallel num_threads(threads_)
    {
      const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
      // Each range's positions by the thread that runs it (no grain's lines
      // written by two cores), then its ghosts.
      for (int t = tid; t < threads_; t += nth) {
        const double start = omp_get_wtime();
        if (!fresh)
          for (Index k = thread_grain_begin_[t]; k < thread_grain_begin_[t + 1]; ++k)
            position_[k] = apply(h, hdiag, grains.reduced[k]);
        share_boundary(grains, table, t);
        range_time_[static_cast<size_t>(t)].seconds += omp_get_wtime() - start;
      }
#pragma omp barrier
      ranges(c, tid, nth);
    }
    balance_after_pass();
  }
  return stress(in.volume);
}

DriftFlags ForcePass::drift_and_run(const ForcePassInput& in, Grains& grains, ContactTable& table,
                                    const DriftRange& drift, bool stale_list, Mat3& stress_out) {
  prepare(in, grains, table);
  positions_fresh_ = false;
  const Context c{in, grains, table, is_diagonal(in.velocity_gradient),
                  Branches{position_.data(), image_.data(), table.image_code.data(), in.cell}};
  drift_flags_.resize(static_cast<size_t>(threads_));
  DriftFlags all;
  bool forces = false;
#pragma omp parallel num_threads(threads_)
  {
    const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
    // The drift of the grains whose pairs this thread runs: what it writes
    // (velocity, spin, s, x = H s) is read again by the same core, but for the
    // few grains of the cross pairs.
    DriftFlags mine;
    for (int t = tid; t < threads_; t += nth) {
      const double start = omp_get_wtime();
      drift(thread_grain_begin_[t], thread_grain_begin_[t + 1], mine);
      share_boundary(grains, table, t);
      range_time_[static_cast<size_t>(t)].seconds += omp_get_wtime() - start;
    }
    drift_flags_[static_cast<size_t>(tid)].flags = mine;
    // The step's one barrier: every grain drifted, every range's copies made.
#pragma omp barrier
    DriftFlags seen;  // the same on every thread: max and or are exact
    for (int k = 0; k < nth; ++k) seen.combine(drift_flags_[static_cast<size_t>(k)].flags);
    const bool go = !stale_list && !seen.moved;
    if (go) ranges(c, tid, nth);
#pragma omp master
    {
      all = seen;
      forces = go;
    }
  }
  if (forces) {
    stress_out = stress(in.volume);
    balance_after_pass();
  }
  all.forces = forces;
  return all;
}

void ForcePass::refresh_images(const Mat3& h) {
  for (int c = 0; c < kImageCount; ++c) image_[c] = h * image_of_code(c);
}

void ForcePass::refresh_geometry(const Mat3& h, std::span<const Vec3> reduced) {
  refresh_images(h);
  const bool hdiag = is_diagonal(h);
  position_.resize(reduced.size());
  for (size_t k = 0; k < position_.size(); ++k) position_[k] = apply(h, hdiag, reduced[k]);
}

Vec3 ForcePass::pair_branch(const NeighborPair& pair, Index p, const ContactTable& table,
                            const Mat3& h) const {
  const Branches branch{position_.data(), image_.data(), table.image_code.data(), h};
  return branch(pair, p);
}

}  // namespace packwave
