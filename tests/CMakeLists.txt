# tests/, one directory by what its tests test:
#   common/    portable ktest tests of common/ (host runner in runner/, target runner in the
#              firmware self-test image); golden/ the scripts that write their golden values
#   fwapp/     the portable firmware application (firmware/app) on the simulated board
#   board/     the KL-1 board drivers and start-up sequences against a register model
#   host/      the host library
#   sim/       the simulator itself: its models, buses and generator, kinelog-sim record
#   e2e/       both programs end to end: command lines, USB, sync bench, report, demo
#   firmware/  the target images: QEMU runs, budgets, no semihosting
#   bench/     the kinematics benchmark (support/: a helper it shares with tests/host)
#   mutants/   the mutation check: faults compiled in, which the named tests must catch
# board, fwapp, host and sim are GoogleTest executables; fwapp, host and sim drive the simulator.
include(GoogleTest)
# The checks that need Debian's numpy/scipy (golden vectors, the report's numbers, the .mat)
# run this interpreter, not whichever python3 comes first on the PATH.
find_program(KINELOG_DEBIAN_PYTHON3 python3 HINTS /usr/bin NO_DEFAULT_PATH)

# A GoogleTest executable of SOURCES, every test a ctest; the tests find the programs
# this build made and the recordings beside the clone.
function(kinelog_add_gtest_executable target)
    add_executable(${target} ${ARGN})
    target_link_libraries(${target} PRIVATE GTest::gtest_main kinelog_warnings)
    target_compile_definitions(${target} PRIVATE
        KINELOG_SHARED_DATA="${KINELOG_SHARED_DATA}"
        KINELOG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(common)
add_subdirectory(golden)
add_subdirectory(board)
add_subdirectory(fwapp)
add_subdirectory(host)
add_subdirectory(sim)
add_subdirectory(e2e)
add_subdirectory(firmware)
add_subdirectory(bench)
add_subdirectory(mutants)
