# DDS Security test peer for tests/cli/e2e_security.sh (lands in build/bin like every program):
# a participant with an identity's security files that tries what access control must refuse.
add_executable(security_probe security_probe.cpp ${PROJECT_SOURCE_DIR}/services/common/dds_security.cpp)
target_include_directories(security_probe PRIVATE ${PROJECT_SOURCE_DIR}/services)
target_link_libraries(security_probe PRIVATE urbantoll::proto urbantoll_warnings)
