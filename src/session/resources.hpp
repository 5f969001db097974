// What every use case decides the same way for both front doors (the CLI's
// commands and the Python package): how many threads a run takes, and whether
// freed memory stays with the process.
#pragma once

#include "dynamics/simulation.hpp"

namespace packwave::session {

/// The threads of a run that starts from `sim`, as `run.threads` asks: a count
/// (>= 1) as it is; 0 (auto) measured on trial steps of copies of `sim`
/// (measured_auto_threads, dynamics/simulation.hpp: more than one thread only
/// where they are faster) when `sim` is a packing, or the grain count's
/// (auto_threads) when `sim` is the gas of a preparation's first step, whose
/// dilute steps are no measure of the run that jams it
/// (docs/performance.md, "Two threads").
enum class ThreadTrial { Packing, Gas };
void choose_threads(Simulation& sim, long configured, ThreadTrial trial, long trial_steps = 300);

/// Freed memory stays with the process, for its next allocations, in the use
/// cases that solve stiffness matrices (compress, moduli, pulse): each solve
/// allocates and frees a few hundred MB (CHOLMOD's factor, OpenBLAS's buffers),
/// which glibc otherwise maps afresh (mmap above 32 MiB) and the kernel faults
/// in page by page (docs/performance.md, "Stiffness solve"). Not in the others:
/// it raises the peak memory of a large `run` (same page). A process-wide
/// setting of glibc's allocator (mallopt), set once and never undone.
void keep_freed_memory();

}  // namespace packwave::session
