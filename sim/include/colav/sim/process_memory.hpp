#pragma once

namespace colav::sim {

/// Tells the C library to keep the memory that drives free for the drives after them, instead
/// of handing it back to the kernel. Every drive builds a planner whose buffers are megabytes
/// (the hit memory's window, the grids, the search's arrays); by default glibc returns them when
/// the drive ends and the next drive faults them in again page by page, which cost about a fifth
/// of a BARN drive's CPU time in a batch, and with two workers the kernel's page-table and TLB
/// work for the one address space was shared between them. Process-wide and for the process's
/// life: for programs that run many drives one after another (colav-sim, the benchmarks). Does
/// nothing outside glibc.
void keepFreedMemoryForReuse();

}  // namespace colav::sim
