//! The `climb` command: parses flags, calls the library, prints. Exit codes: 0 success or
//! feasible, 1 infeasible (a result), 2 bad input or usage.

mod cli;

fn main() {
    std::process::exit(cli::run());
}
