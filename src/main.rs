//! The `trackopt` binary: the command line of the library's `cli` feature. Exit codes: 0 success,
//! 1 runtime failure, 2 bad input, 3 infeasible problem, 124 time limit, 130 interrupted.

use std::process::ExitCode;

/// mimalloc in place of the system allocator: the solver's swarm, simplex and QP phases allocate
/// small vectors at a high rate, and with it `solve problems/sepang-robust.json` takes about a
/// tenth less time (results/bench.md). The library leaves the allocator to its user.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    trackopt::cli_main()
}
