# Issue 7: the HIL bench scenario against the simulated logger, and its refusals.
set(KINELOG_SYNC_TEST_DIR ${CMAKE_BINARY_DIR}/sync-tests)
file(MAKE_DIRECTORY ${KINELOG_SYNC_TEST_DIR})
set(KINELOG_SCENARIOS ${KINELOG_ROOT}/tests/e2e/scenarios)

kinelog_add_cli_test(NAME sync.bench_scenario_simulated
         COMMAND kinelog-sim bench ${KINELOG_SCENARIOS}/sync_session.bench
         EXPECT_EXIT 0
         EXPECT_OUTPUT "PASS sync-timing 5.0 us: session [0-9]+: 20 of 20 pulses shared.*5 checks, 0 failed \\(simulated logger\\)")
set_tests_properties(sync.bench_scenario_simulated PROPERTIES LABELS "sim;sync" TIMEOUT 60)

# A check that does not hold must fail the run (the bench can fail).
file(WRITE ${KINELOG_SYNC_TEST_DIR}/wrong_count.bench
     "press\nwait 1\nsync 5 3\nwait 0.5\npress\nwait 0.5\ndownload\nexpect sync-edges 31\n")
kinelog_add_cli_test(NAME sync.bench_failing_check_fails
         COMMAND kinelog-sim bench ${KINELOG_SYNC_TEST_DIR}/wrong_count.bench
         EXPECT_EXIT 1 EXPECT_OUTPUT "checks, 1 failed \\(simulated logger\\)")
set_tests_properties(sync.bench_failing_check_fails PROPERTIES LABELS "sim;sync")
kinelog_add_cli_test(NAME sync.bench_failing_check_says_what
         COMMAND kinelog-sim bench ${KINELOG_SYNC_TEST_DIR}/wrong_count.bench
         EXPECT_EXIT 1
         EXPECT_OUTPUT "FAIL sync-edges 31: session 1: 30 SYNC edges")
set_tests_properties(sync.bench_failing_check_says_what PROPERTIES LABELS "sim;sync")

file(WRITE ${KINELOG_SYNC_TEST_DIR}/bad_step.bench "press\nsnyc 5 3\ndownload\n")
kinelog_add_cli_test(NAME sync.bench_rejects_an_unknown_step
         COMMAND kinelog-sim bench ${KINELOG_SYNC_TEST_DIR}/bad_step.bench
         EXPECT_EXIT 1
         EXPECT_OUTPUT "bad_step.bench:2:1: unknown step 'snyc'")
set_tests_properties(sync.bench_rejects_an_unknown_step PROPERTIES LABELS "sim;sync")
file(WRITE ${KINELOG_SYNC_TEST_DIR}/short_train.bench "sync 5 1\ndownload\n")
kinelog_add_cli_test(NAME sync.bench_rejects_a_train_too_short_to_place
         COMMAND kinelog-sim bench ${KINELOG_SYNC_TEST_DIR}/short_train.bench
         EXPECT_EXIT 1
         EXPECT_OUTPUT "short_train.bench:1:1: sync: .*fewer than 10 pulses")
set_tests_properties(sync.bench_rejects_a_train_too_short_to_place PROPERTIES LABELS "sim;sync")
file(WRITE ${KINELOG_SYNC_TEST_DIR}/three_tolerances.bench
     "press\nwait 1\nsync 5 3\nwait 0.5\npress\nwait 0.5\ndownload\nexpect sync-timing 1 2 3\n")
kinelog_add_cli_test(NAME sync.bench_sync_timing_takes_one_or_two_tolerances
         COMMAND kinelog-sim bench ${KINELOG_SYNC_TEST_DIR}/three_tolerances.bench
         EXPECT_EXIT 1
         EXPECT_OUTPUT "three_tolerances.bench:8:1: 'expect sync-timing' takes one or two values")
set_tests_properties(sync.bench_sync_timing_takes_one_or_two_tolerances PROPERTIES
    LABELS "sim;sync")
file(WRITE ${KINELOG_SYNC_TEST_DIR}/no_download.bench "press\nwait 1\n")
kinelog_add_cli_test(NAME sync.bench_rejects_a_scenario_without_download
         COMMAND kinelog-sim bench ${KINELOG_SYNC_TEST_DIR}/no_download.bench
         EXPECT_EXIT 1
         EXPECT_OUTPUT "no 'download' step")
set_tests_properties(sync.bench_rejects_a_scenario_without_download PROPERTIES LABELS "sim;sync")

# One scenario file, both modes. The real-bench mode drives its pins through libgpiod
# (host/gpio_trigger.hpp, as on a bench) into an emulated gpiochip wired to the simulated
# logger, and downloads with `kinelog download` over the emulated USB bus.
kinelog_add_cli_test(NAME sync.bench_live_scenario_simulated
         COMMAND kinelog-sim bench ${KINELOG_SCENARIOS}/live_session.bench
         EXPECT_EXIT 0
         EXPECT_OUTPUT "PASS sync-edges 32.*PASS sync-timing 1.0 us: session 1: 16 of 16 pulses shared.*5 checks, 0 failed \\(simulated logger\\)")
set_tests_properties(sync.bench_live_scenario_simulated PROPERTIES LABELS "sim;sync" TIMEOUT 60)
file(MAKE_DIRECTORY ${KINELOG_SYNC_TEST_DIR}/real-mode)
kinelog_add_cli_test(NAME sync.bench_live_scenario_real_mode_on_the_wired_simulator
         COMMAND kinelog-sim attach --gpiochip gpiochip0 --
                 $<TARGET_FILE:kinelog-sim> bench --real --chip gpiochip0 --kinelog $<TARGET_FILE:kinelog>
                 --work-dir ${KINELOG_SYNC_TEST_DIR}/real-mode ${KINELOG_SCENARIOS}/live_session.bench
         EXPECT_EXIT 0
         EXPECT_OUTPUT "PASS sync-timing 20000.0 us: session 1: 16 of 16 pulses shared.*5 checks, 0 failed \\(real logger\\)")
set_tests_properties(sync.bench_live_scenario_real_mode_on_the_wired_simulator PROPERTIES
    LABELS "sim;sync;usb" TIMEOUT 120)
