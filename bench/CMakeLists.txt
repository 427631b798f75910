# Google Benchmark programs (figures for docs and issue notes come from these).
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE urbantoll::gnss urbantoll::tolling urbantoll::sim urbantoll_warnings
    benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE URBANTOLL_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data")
endforeach()
# store_bench makes a fresh PostgreSQL database per run (libpq).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BENCH_PQ REQUIRED IMPORTED_TARGET libpq)
target_link_libraries(store_bench PRIVATE PkgConfig::BENCH_PQ)
