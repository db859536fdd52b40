# Firmware tests: the self-test image on the emulated Cortex-M4, the mutant that must
# fail, the fault record across a reset, the memory budget of the logger image, and the
# logger image's freedom from semihosting. The images come from the firmware external
# project in ${CMAKE_BINARY_DIR}/firmware.

if(NOT KINELOG_BUILD_FIRMWARE)
    return()
endif()

set(KINELOG_FW_FLASH_BUDGET 262144 CACHE STRING "Flash budget of kinelog-fw.elf in bytes")
set(KINELOG_FW_SRAM_BUDGET 98304 CACHE STRING "SRAM budget of kinelog-fw.elf in bytes (stack included)")

find_program(KINELOG_QEMU_ARM qemu-system-arm REQUIRED)
find_program(KINELOG_ARM_SIZE arm-none-eabi-size REQUIRED)
find_program(KINELOG_ARM_OBJDUMP arm-none-eabi-objdump REQUIRED)
find_program(KINELOG_ARM_NM arm-none-eabi-nm REQUIRED)

set(fw_dir ${CMAKE_BINARY_DIR}/firmware)
set(fw_scripts ${KINELOG_ROOT}/tests/firmware)

add_test(NAME firmware.selftest.qemu
    COMMAND ${CMAKE_COMMAND} -DQEMU=${KINELOG_QEMU_ARM} -DELF=${fw_dir}/kinelog-selftest.elf
            -DMODE=selftest -DEXPECT_FAILED=0 -P ${fw_scripts}/run_qemu.cmake)
# The same tests with one golden value changed (KINELOG_SELFTEST_MUTANT): exactly that
# test must fail, and the image must exit with a failure status.
add_test(NAME firmware.selftest.mutant_fails
    COMMAND ${CMAKE_COMMAND} -DQEMU=${KINELOG_QEMU_ARM} -DELF=${fw_dir}/kinelog-selftest-mutant.elf
            -DMODE=selftest -DEXPECT_FAILED=1
            -DEXPECT_FAILING_TEST=platform.double_operations_are_correctly_rounded
            -P ${fw_scripts}/run_qemu.cmake)
add_test(NAME firmware.fault_record.qemu
    COMMAND ${CMAKE_COMMAND} -DQEMU=${KINELOG_QEMU_ARM} -DELF=${fw_dir}/kinelog-faultdemo.elf
            -DMODE=faultdemo -P ${fw_scripts}/run_qemu.cmake)
# The per-frame sampling-path work on the emulated Cortex-M4 (-icount): < 1 % at 168 MHz.
add_test(NAME firmware.bench.frame_cost
    COMMAND ${CMAKE_COMMAND} -DQEMU=${KINELOG_QEMU_ARM} -DELF=${fw_dir}/kinelog-bench.elf
            -DMODE=bench -DMAX_LOAD_PERCENT=1 -P ${fw_scripts}/run_qemu.cmake)
# ... and the check itself: with a 0 % limit it must fail (cmake -P's status 1), saying so.
kinelog_add_cli_test(NAME firmware.bench.lowered_limit_fails
    COMMAND ${CMAKE_COMMAND} -DQEMU=${KINELOG_QEMU_ARM} -DELF=${fw_dir}/kinelog-bench.elf
            -DMODE=bench -DMAX_LOAD_PERCENT=0 -P ${fw_scripts}/run_qemu.cmake
    EXPECT_EXIT 1 EXPECT_OUTPUT "over the CPU budget: [0-9]+ ppm >= 0 ppm")
set_tests_properties(firmware.selftest.qemu firmware.selftest.mutant_fails firmware.fault_record.qemu
    firmware.bench.frame_cost firmware.bench.lowered_limit_fails PROPERTIES LABELS "firmware;qemu" TIMEOUT 120)

add_test(NAME firmware.budget
    COMMAND ${CMAKE_COMMAND} -DSIZE=${KINELOG_ARM_SIZE} -DELF=${fw_dir}/kinelog-fw.elf
            -DFLASH_BUDGET=${KINELOG_FW_FLASH_BUDGET} -DSRAM_BUDGET=${KINELOG_FW_SRAM_BUDGET}
            -P ${fw_scripts}/check_budget.cmake)
# The budget check itself: with budgets below the image's size it must fail, saying so.
add_test(NAME firmware.budget.lowered_fails
    COMMAND ${CMAKE_COMMAND} -DSIZE=${KINELOG_ARM_SIZE} -DELF=${fw_dir}/kinelog-fw.elf
            -DFLASH_BUDGET=1024 -DSRAM_BUDGET=1024 -DEXPECT_OVER=ON -P ${fw_scripts}/check_budget.cmake)
# Exit status and message both: REQUIRED_REGULAR_EXPRESSION, unlike PASS_REGULAR_EXPRESSION,
# keeps the exit status in the verdict.
set_tests_properties(firmware.budget.lowered_fails PROPERTIES
    REQUIRED_REGULAR_EXPRESSION "over budget: flash [0-9]+ exceeds budget 1024; sram [0-9]+ exceeds budget 1024;")

add_test(NAME firmware.logger.no_semihosting
    COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${KINELOG_ARM_OBJDUMP} -DNM=${KINELOG_ARM_NM}
            -DELF=${fw_dir}/kinelog-fw.elf -P ${fw_scripts}/no_semihosting.cmake)
# ... and the check sees semihosting where there is some (the self-test image).
add_test(NAME firmware.logger.no_semihosting_detects
    COMMAND ${CMAKE_COMMAND} -DOBJDUMP=${KINELOG_ARM_OBJDUMP} -DNM=${KINELOG_ARM_NM}
            -DELF=${fw_dir}/kinelog-selftest.elf -DEXPECT_SEMIHOSTING=ON
            -P ${fw_scripts}/no_semihosting.cmake)
set_tests_properties(firmware.logger.no_semihosting_detects PROPERTIES
    REQUIRED_REGULAR_EXPRESSION "semihosting: [^\n]*bkpt")
set_tests_properties(firmware.budget firmware.budget.lowered_fails firmware.logger.no_semihosting
    firmware.logger.no_semihosting_detects PROPERTIES LABELS "firmware")
