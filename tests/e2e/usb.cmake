# USB acceptance: the simulated logger (the firmware's USB stack on the device-controller
# model) on the emulated bus, driven through the real libusb under umockdev.
add_executable(kinelog_usb_probe ${KINELOG_ROOT}/tests/e2e/usb/usb_probe.cpp)
target_link_libraries(kinelog_usb_probe PRIVATE kinelog_host_usb kinelog_warnings)

set(KINELOG_USB_WORK ${CMAKE_BINARY_DIR}/usb-tests)
set(KINELOG_USB_IMAGE ${KINELOG_USB_WORK}/sessions.img)
file(MAKE_DIRECTORY ${KINELOG_USB_WORK})
add_test(NAME usb.make_image
         COMMAND /bin/sh ${KINELOG_ROOT}/tests/e2e/usb/make_image.sh $<TARGET_FILE_DIR:kinelog>
                 ${KINELOG_USB_IMAGE})
set_tests_properties(usb.make_image PROPERTIES FIXTURES_SETUP usb_image LABELS usb)

add_test(NAME usb.descriptors
         COMMAND kinelog-sim attach -- $<TARGET_FILE:kinelog_usb_probe> descriptors)
add_test(NAME usb.bad_traffic
         COMMAND kinelog-sim attach -- $<TARGET_FILE:kinelog_usb_probe> bad-traffic)
set_tests_properties(usb.descriptors usb.bad_traffic PROPERTIES LABELS usb TIMEOUT 60)

# End to end: every session downloaded through libusb equals the simulator's flash
# bytes; an unplug mid-download keeps the partial file and the next run resumes it.
foreach(t download unplug_resume unplug_points throughput)
    add_test(NAME usb.${t}
             COMMAND /bin/sh ${KINELOG_ROOT}/tests/e2e/usb/${t}.sh $<TARGET_FILE_DIR:kinelog>
                     ${KINELOG_USB_IMAGE} ${KINELOG_USB_WORK}/${t})
    set_tests_properties(usb.${t} PROPERTIES FIXTURES_REQUIRED usb_image LABELS usb TIMEOUT 240)
endforeach()
# A walk from the generator recorded by the simulated logger over USB and by its button,
# downloaded bit-identical to the simulator's flash.
add_test(NAME usb.walk_record
         COMMAND /bin/sh ${KINELOG_ROOT}/tests/e2e/usb/walk_record.sh $<TARGET_FILE_DIR:kinelog>
                 ${KINELOG_USB_WORK}/walk_record)
set_tests_properties(usb.walk_record PROPERTIES LABELS usb TIMEOUT 120)
# The throughput benchmark needs the bus's real-time frames to itself.
set_tests_properties(usb.throughput PROPERTIES RUN_SERIAL TRUE)

# Under the asan preset the programs run under the umockdev preload: ASan must not insist
# on coming first, and the preload's own leak is suppressed by name (tests/e2e/usb/lsan.supp).
if(KINELOG_SANITIZE)
    set_tests_properties(usb.descriptors usb.bad_traffic usb.download usb.unplug_resume usb.unplug_points
        usb.walk_record PROPERTIES ENVIRONMENT
        "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=1;LSAN_OPTIONS=suppressions=${KINELOG_ROOT}/tests/e2e/usb/lsan.supp")
    # Throughput under ASan measures the sanitizer, not the design: it is a Release benchmark.
    set_tests_properties(usb.throughput PROPERTIES DISABLED TRUE)
endif()
