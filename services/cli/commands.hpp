// The urbantoll subcommands: each registers its options on a CLI11 app and runs.
// The command-line contract (names, columns) is documented in docs/cli.md.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace urbantoll::cli {

/// Adds `solve` to app; the returned function runs it (exit code).
std::function<int()> add_solve_command(CLI::App& app);
/// Adds `eval` to app.
std::function<int()> add_eval_command(CLI::App& app);
/// Adds `serve` (services/server) to app.
std::function<int()> add_serve_command(CLI::App& app);
/// Adds `replay` (services/replay) to app.
std::function<int()> add_replay_command(CLI::App& app);
/// Adds `sim` (services/sim) to app.
std::function<int()> add_sim_command(CLI::App& app);

}  // namespace urbantoll::cli
