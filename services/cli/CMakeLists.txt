# The urbantoll program: solve, eval, serve, replay, sim. Each subcommand lives in its own folder:
# services/cli (entry, solve, eval), services/server (serve), services/replay (replay), services/sim
# (sim; its engine is the urbantoll::sim library), with the
# DDS conversions shared in services/common.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
  ${CMAKE_SOURCE_DIR}/services/common/*.cpp
  ${CMAKE_SOURCE_DIR}/services/server/*.cpp
  ${CMAKE_SOURCE_DIR}/services/replay/*.cpp
  ${CMAKE_SOURCE_DIR}/services/sim/*.cpp)
add_executable(urbantoll ${CLI_SOURCES})
target_include_directories(urbantoll PRIVATE ${CMAKE_SOURCE_DIR}/services)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
target_link_libraries(urbantoll PRIVATE urbantoll::gnss urbantoll::tolling urbantoll::sim urbantoll::proto urbantoll_warnings CLI11::CLI11 spdlog::spdlog
  nlohmann_json::nlohmann_json SQLite::SQLite3 Threads::Threads
  cpp-httplib)  # Debian builds cpp-httplib split: header + libcpp-httplib.so
target_compile_definitions(urbantoll PRIVATE URBANTOLL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
