# The simulator's engine (ray tracer, scenes, signals, traffic) is a library of its own so its
# tests and benchmarks link it; the urbantoll program composes it with the other commands.
file(GLOB_RECURSE SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*/*.cpp)
if(SIM_SOURCES)
  add_library(sim STATIC ${SIM_SOURCES})
  target_include_directories(sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(sim PUBLIC urbantoll::gnss urbantoll::tolling Eigen3::Eigen
    PRIVATE urbantoll_warnings nlohmann_json::nlohmann_json)
else()
  add_library(sim INTERFACE)
endif()
add_library(urbantoll::sim ALIAS sim)

# The services as libraries, each unit-tested on its own (tests/services), composed by the thin
# `urbantoll` program in services/cli: common (DDS conversions, security, log escaping), the fix
# CSV of `solve` (also written by replay), server (everything `serve` runs but its command line)
# and replay (likewise).
add_library(service_common STATIC common/dds_convert.cpp common/dds_security.cpp common/positioning_settings.cpp
  common/trench_sections.cpp common/road_map.cpp common/charges_csv.cpp
  common/charging_settings.cpp common/charge_fix_convert.cpp)
target_include_directories(service_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(service_common PUBLIC urbantoll::gnss urbantoll::tolling urbantoll::proto CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE urbantoll_warnings)
add_library(urbantoll::service_common ALIAS service_common)

add_library(fix_csv STATIC cli/fix_writer.cpp)
target_include_directories(fix_csv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fix_csv PUBLIC urbantoll::gnss PRIVATE urbantoll_warnings)

find_package(Threads REQUIRED)
file(GLOB SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/*.cpp)
list(FILTER SERVER_SOURCES EXCLUDE REGEX "serve_command\\.cpp$")
add_library(server STATIC ${SERVER_SOURCES})
target_link_libraries(server PUBLIC urbantoll::service_common urbantoll::tolling spdlog::spdlog Threads::Threads
  PRIVATE urbantoll_warnings nlohmann_json::nlohmann_json cpp-httplib)
add_library(urbantoll::server ALIAS server)

file(GLOB REPLAY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/replay/*.cpp)
list(FILTER REPLAY_SOURCES EXCLUDE REGEX "replay_command\\.cpp$")
add_library(replay STATIC ${REPLAY_SOURCES})
target_link_libraries(replay PUBLIC urbantoll::service_common fix_csv Threads::Threads PRIVATE urbantoll_warnings)
add_library(urbantoll::replay ALIAS replay)

# The audit (docs/audit.md): read-only queries over a store's AuditReader, their JSON, the HTML
# trip report and the HTTP API; `audit`'s command line (audit_command.cpp) goes into the program.
file(GLOB AUDIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/audit/*.cpp)
list(FILTER AUDIT_SOURCES EXCLUDE REGEX "audit_command\\.cpp$")
add_library(audit STATIC ${AUDIT_SOURCES})
target_link_libraries(audit PUBLIC urbantoll::service_common urbantoll::tolling nlohmann_json::nlohmann_json
  PRIVATE urbantoll_warnings cpp-httplib)
add_library(urbantoll::audit ALIAS audit)

add_subdirectory(cli)
