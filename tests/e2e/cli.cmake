# Command-line basics of both programs.
add_test(NAME cli.kinelog.help COMMAND kinelog --help)
kinelog_add_cli_test(NAME cli.kinelog.unknown_verb COMMAND kinelog no-such-verb
    EXPECT_EXIT 2 EXPECT_OUTPUT "unknown verb 'no-such-verb'")
add_test(NAME cli.kinelog-sim.help COMMAND kinelog-sim --help)
# Every verb's --help explains its inputs, outputs and exit statuses (the rules are in
# tests/e2e/cli/check_verb_help.cmake); the verb list is read from the program's own --help,
# so a new verb is checked without touching this file.
add_test(NAME cli.kinelog.verb_help
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:kinelog> -P ${KINELOG_ROOT}/tests/e2e/cli/check_verb_help.cmake)
add_test(NAME cli.kinelog-sim.verb_help
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:kinelog-sim> -P ${KINELOG_ROOT}/tests/e2e/cli/check_verb_help.cmake)

# Progress of kinematics on a long session: a log line per stage, none with -q, and on a
# terminal (script(1), util-linux's, Debian's bsdutils) rewritten percentages no more often
# than the rate limit. Without script(1) the first two parts run and the test reports
# itself skipped (status 77); KINELOG_REQUIRE_ALL_TESTS makes a missing script(1) an error.
find_program(KINELOG_SCRIPT script)
if(NOT KINELOG_SCRIPT)
    set(KINELOG_SCRIPT "")
    set(kinelog_no_script "script(1) not found (bsdutils): the terminal part of cli.kinelog.kinematics.progress")
    if(KINELOG_REQUIRE_ALL_TESTS)
        message(FATAL_ERROR "${kinelog_no_script} cannot run, and KINELOG_REQUIRE_ALL_TESTS is ON (run scripts/setup.sh)")
    endif()
    message(WARNING "${kinelog_no_script} is skipped")
endif()
add_test(NAME cli.kinelog.kinematics.progress
    COMMAND ${KINELOG_ROOT}/tests/e2e/cli/kinematics_progress.sh $<TARGET_FILE_DIR:kinelog>
            ${CMAKE_BINARY_DIR}/test-kinematics-progress "${KINELOG_SCRIPT}")
set_tests_properties(cli.kinelog.kinematics.progress PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)

# docs/cli.md names every option each verb's --help shows (tests/e2e/cli/check_cli_doc.py).
find_program(KINELOG_PYTHON3 python3)
if(KINELOG_PYTHON3)
    add_test(NAME cli.docs_name_every_option
        COMMAND ${KINELOG_PYTHON3} ${KINELOG_ROOT}/tests/e2e/cli/check_cli_doc.py ${KINELOG_ROOT}/docs/cli.md
                $<TARGET_FILE:kinelog> $<TARGET_FILE:kinelog-sim>)
else()
    kinelog_add_skipped_tests(REASON "python3 not found" TESTS cli.docs_name_every_option)
endif()
