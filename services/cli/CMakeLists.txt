# The urbantoll program: solve, eval, serve, replay, sim, trench, roads, audit. Each subcommand's command line lives
# beside its library (services/server/serve_command.cpp, services/replay/replay_command.cpp,
# services/sim/sim_command.cpp); services/cli holds the entry point, solve, eval, trench and roads.
add_executable(urbantoll main.cpp solve_command.cpp sat_subset.cpp eval_command.cpp trench_command.cpp trench_learn_command.cpp
  roads_command.cpp
  ${CMAKE_SOURCE_DIR}/services/server/serve_command.cpp
  ${CMAKE_SOURCE_DIR}/services/replay/replay_command.cpp
  ${CMAKE_SOURCE_DIR}/services/sim/sim_command.cpp
  ${CMAKE_SOURCE_DIR}/services/audit/audit_command.cpp)
target_include_directories(urbantoll PRIVATE ${CMAKE_SOURCE_DIR}/services)
target_link_libraries(urbantoll PRIVATE urbantoll::server urbantoll::replay urbantoll::sim urbantoll::audit fix_csv
  urbantoll_warnings CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_definitions(urbantoll PRIVATE URBANTOLL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
