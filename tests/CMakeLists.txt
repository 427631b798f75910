# GTest suites; test data lives in tests/data (see SOURCE.md files there).
include(GoogleTest)
file(GLOB_RECURSE GNSS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/libgnss/*.cpp)
add_executable(gnss_tests ${GNSS_TEST_SOURCES})
target_link_libraries(gnss_tests PRIVATE urbantoll::gnss urbantoll_warnings GTest::gtest_main
  SUNDIALS::arkode_shared SUNDIALS::nvecserial_shared)
target_compile_definitions(gnss_tests PRIVATE
  URBANTOLL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  URBANTOLL_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
target_include_directories(gnss_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
gtest_discover_tests(gnss_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

file(GLOB CLI_TEST_SCRIPTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${CLI_TEST_SCRIPTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${script} ${CMAKE_BINARY_DIR}/bin ${CMAKE_CURRENT_SOURCE_DIR}/data)
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 600)
endforeach()

# libtolling suites (map import, store).
file(GLOB_RECURSE TOLLING_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/libtolling/*.cpp)
add_executable(tolling_tests ${TOLLING_TEST_SOURCES})
target_link_libraries(tolling_tests PRIVATE urbantoll::tolling urbantoll_warnings GTest::gtest_main)
target_compile_definitions(tolling_tests PRIVATE URBANTOLL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
target_include_directories(tolling_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
find_package(SQLite3 REQUIRED)
target_link_libraries(tolling_tests PRIVATE SQLite::SQLite3)
gtest_discover_tests(tolling_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# Simulator suites (ray tracer, scenes, signals, traffic, outputs).
file(GLOB_RECURSE SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
if(SIM_TEST_SOURCES)
  add_executable(sim_tests ${SIM_TEST_SOURCES})
  target_link_libraries(sim_tests PRIVATE urbantoll::sim urbantoll_warnings GTest::gtest_main)
  target_compile_definitions(sim_tests PRIVATE URBANTOLL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
add_subdirectory(interop)
add_subdirectory(security)

# Service libraries (services/common, server, replay) tested on their own.
file(GLOB SERVICES_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/services/*.cpp)
add_executable(services_tests ${SERVICES_TEST_SOURCES})
target_link_libraries(services_tests PRIVATE urbantoll::server urbantoll::replay urbantoll::audit cpp-httplib urbantoll_warnings GTest::gtest_main)
target_include_directories(services_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(services_tests PRIVATE URBANTOLL_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(services_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
