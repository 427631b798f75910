# libtolling: the city side (road network and buildings imported from OpenStreetMap, zones and
# tariffs, trips and charges, the store). Knows nothing of DDS; uses libgnss for frames and time.
file(GLOB_RECURSE LIBTOLLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(tolling STATIC ${LIBTOLLING_SOURCES})
add_library(urbantoll::tolling ALIAS tolling)
target_include_directories(tolling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(EXPAT REQUIRED)
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GEOS REQUIRED IMPORTED_TARGET geos)
pkg_check_modules(PQ REQUIRED IMPORTED_TARGET libpq)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(tolling
  PUBLIC urbantoll::gnss Eigen3::Eigen
  PRIVATE urbantoll_warnings SQLite::SQLite3 Threads::Threads nlohmann_json::nlohmann_json
          PkgConfig::GEOS PkgConfig::PQ OpenSSL::Crypto EXPAT::EXPAT ZLIB::ZLIB BZip2::BZip2
          ${GeographicLib_LIBRARIES})
target_include_directories(tolling PRIVATE ${GeographicLib_INCLUDE_DIRS})
