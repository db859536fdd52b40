# Tests of a program's exit status and output, and tests that cannot run here.
#
# kinelog_add_cli_test(NAME name COMMAND program args... EXPECT_EXIT n [EXPECT_OUTPUT regex])
#   runs COMMAND through cmake/run_cli_test.cmake, which passes only if the exit status is n
#   and (when given) the output, stdout and stderr together, matches regex. Use it instead
#   of PASS_REGULAR_EXPRESSION (with which ctest ignores the exit status) and of WILL_FAIL
#   (which passes on any failure, a missing file as well as the one named). A program that
#   is a target of this build may be named by its target name, as with add_test. Other test
#   properties (LABELS, FIXTURES_*, TIMEOUT) are set on NAME as usual. An argument may not
#   contain ';' (it would be split into two).
#
# kinelog_add_skipped_tests(REASON text TESTS name...)
#   for tests that need a tool this machine lacks: with KINELOG_REQUIRE_ALL_TESTS (CI,
#   scripts/test.sh) configuring fails with REASON; otherwise each named test exists and
#   reports "Skipped" with REASON, so that a missing tool never makes a test disappear.

option(KINELOG_REQUIRE_ALL_TESTS
       "Fail the configure when a tool some test needs is missing (CI), instead of skipping the test"
       OFF)

set(KINELOG_RUN_CLI_TEST ${CMAKE_CURRENT_LIST_DIR}/run_cli_test.cmake)

function(kinelog_add_cli_test)
    cmake_parse_arguments(PARSE_ARGV 0 arg "" "NAME;EXPECT_EXIT;EXPECT_OUTPUT" "COMMAND")
    if(NOT arg_NAME OR NOT arg_COMMAND OR "${arg_EXPECT_EXIT}" STREQUAL "")
        message(FATAL_ERROR "kinelog_add_cli_test: NAME, COMMAND and EXPECT_EXIT are required")
    endif()
    if(arg_UNPARSED_ARGUMENTS)
        message(FATAL_ERROR "kinelog_add_cli_test(${arg_NAME}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
    endif()
    list(POP_FRONT arg_COMMAND program)
    if(TARGET ${program})
        set(program $<TARGET_FILE:${program}>)
    endif()
    set(expect_output)
    if(DEFINED arg_EXPECT_OUTPUT)
        set(expect_output -DEXPECT_OUTPUT=${arg_EXPECT_OUTPUT})
    endif()
    add_test(NAME ${arg_NAME}
        COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=${arg_EXPECT_EXIT} ${expect_output}
                -P ${KINELOG_RUN_CLI_TEST} -- ${program} ${arg_COMMAND})
endfunction()

function(kinelog_add_skipped_tests)
    cmake_parse_arguments(PARSE_ARGV 0 arg "" "REASON" "TESTS")
    list(JOIN arg_TESTS ", " names)
    if(KINELOG_REQUIRE_ALL_TESTS)
        message(FATAL_ERROR "${arg_REASON}: ${names} cannot run, and "
                            "KINELOG_REQUIRE_ALL_TESTS is ON (run scripts/setup.sh)")
    endif()
    message(WARNING "${arg_REASON}: skipping ${names}")
    foreach(t ${arg_TESTS})
        add_test(NAME ${t} COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: ${arg_REASON}")
        set_tests_properties(${t} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED: ")
    endforeach()
endfunction()
