# The host library: formats, calibration, kinematics, reference and sync, the verbs
# through the program; the simulator's generator supplies the walks.
file(GLOB KINELOG_HOST_TEST_SOURCES CONFIGURE_DEPENDS *.cpp)
kinelog_add_gtest_executable(kinelog_host_tests ${KINELOG_HOST_TEST_SOURCES})
target_link_libraries(kinelog_host_tests PRIVATE kinelog_host_device kinelog_host_report
                      kinelog_host_research kinelog_sim nlohmann_json::nlohmann_json)
# The kinematics acceptance low-passes its truth with scipy (scipy_lowpass.py), not with the
# filter under test; without Debian's python3 that test fails and says so.
target_compile_definitions(kinelog_host_tests PRIVATE
    KINELOG_DEBIAN_PYTHON3="${KINELOG_DEBIAN_PYTHON3}"
    KINELOG_SCIPY_LOWPASS="${CMAKE_CURRENT_SOURCE_DIR}/scipy_lowpass.py")
