// The urbantoll subcommands: each registers its options on a CLI11 app and runs.
// The command-line contract (names, columns) is documented in docs/cli.md.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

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
/// A `trench` subcommand defined in its own file: adds itself to the `trench` app, returns its runner.
using TrenchSubcommand = std::function<std::function<int()>(CLI::App& trench)>;
/// Adds `trench` (street sections, docs/urban-trench.md) with `derive` (trench_command.cpp) and the
/// subcommands in `more`, e.g. {add_trench_learn_command}; the returned function runs the one chosen.
std::function<int()> add_trench_command(CLI::App& app, const std::vector<TrenchSubcommand>& more = {});
/// Adds `trench learn` (trench_learn_command.cpp) to the `trench` app: a TrenchSubcommand.
std::function<int()> add_trench_learn_command(CLI::App& trench);
/// Adds `roads` with `match` (roads_command.cpp: fixes onto the roads by the nearest-segment or HMM
/// baseline, docs/map-matching-baselines.md).
std::function<int()> add_roads_command(CLI::App& app);
/// Adds `audit` (services/audit/audit_command.cpp: charges, totals, explain, verify, integrity,
/// report, http; docs/audit.md).
std::function<int()> add_audit_command(CLI::App& app);

}  // namespace urbantoll::cli
