#include "session/resources.hpp"

#include <malloc.h>

namespace packwave::session {

void choose_threads(Simulation& sim, long configured, ThreadTrial trial, long trial_steps) {
  if (configured > 0) {
    sim.set_threads(static_cast<int>(configured));
    return;
  }
  sim.set_threads(0);  // auto_threads(N)
  if (trial == ThreadTrial::Packing) sim.set_threads(measured_auto_threads(sim, trial_steps));
}

void keep_freed_memory() {
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace packwave::session
