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

add_subdirectory(cli)
