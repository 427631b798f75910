// urbantoll: GNSS positioning and road charging back-end, command-line entry point.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"urbantoll: trustworthy GNSS positions in urban canyons, for distance-based road charging"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "urbantoll 0.1.0");
  std::map<std::string, std::function<int()>> runners;
  runners["solve"] = urbantoll::cli::add_solve_command(app);
  runners["eval"] = urbantoll::cli::add_eval_command(app);
  runners["serve"] = urbantoll::cli::add_serve_command(app);
  runners["replay"] = urbantoll::cli::add_replay_command(app);
  runners["sim"] = urbantoll::cli::add_sim_command(app);
  runners["trench"] = urbantoll::cli::add_trench_command(app, {urbantoll::cli::add_trench_learn_command});
  runners["roads"] = urbantoll::cli::add_roads_command(app);
  runners["audit"] = urbantoll::cli::add_audit_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto* sub : app.get_subcommands()) return runners.at(sub->get_name())();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "urbantoll: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
