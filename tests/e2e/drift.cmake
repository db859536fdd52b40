# Issue 19 point 7: the simulated logger's crystal drifts (kinelog-sim record --clock-ppm,
# --temperature), and `kinelog align` recovers the drift end to end, through the flash
# image and the USB download (tests/e2e/drift/clock_drift.sh). The check needs any python3
# (the standard library only).
find_program(KINELOG_PYTHON3 python3)
if(KINELOG_PYTHON3)
    # The exit status decides: the script stops at the first failing step; the check exits 1.
    add_test(NAME sync.clock_drift_recovered_end_to_end
             COMMAND /bin/sh ${KINELOG_ROOT}/tests/e2e/drift/clock_drift.sh
                     $<TARGET_FILE_DIR:kinelog> ${KINELOG_PYTHON3} ${CMAKE_BINARY_DIR}/drift-tests)
else()
    kinelog_add_skipped_tests(REASON "python3 not found" TESTS sync.clock_drift_recovered_end_to_end)
endif()
set_tests_properties(sync.clock_drift_recovered_end_to_end PROPERTIES LABELS "sim;sync;usb"
    TIMEOUT 120)
# Under the asan preset `kinelog download` runs under the umockdev preload, as in the USB tests.
if(KINELOG_SANITIZE)
    set_tests_properties(sync.clock_drift_recovered_end_to_end PROPERTIES ENVIRONMENT
        "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=1;LSAN_OPTIONS=suppressions=${KINELOG_ROOT}/tests/e2e/usb/lsan.supp")
endif()
