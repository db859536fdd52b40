# The logger image must never execute a semihosting call: on a board without a debugger
# the BKPT 0xAB traps into HardFault. Fails on any BKPT/SVC 0xAB instruction or any
# semihosting symbol of newlib's librdimon in the image.
#   cmake -DOBJDUMP=arm-none-eabi-objdump -DNM=arm-none-eabi-nm -DELF=... -P no_semihosting.cmake
execute_process(COMMAND ${OBJDUMP} -d ${ELF} OUTPUT_VARIABLE code RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${OBJDUMP} failed")
endif()
string(REGEX MATCHALL "[^\n]*\t(bkpt|svc)[^\n]*0x0*ab[^\n]*" calls "${code}")
execute_process(COMMAND ${NM} ${ELF} OUTPUT_VARIABLE symbols)
string(REGEX MATCHALL "(initialise_monitor_handles|_swiwrite|_swiopen|_kill_shared)" sym "${symbols}")
string(LENGTH "${code}" code_length)
message("disassembly: ${code_length} characters")
if(calls OR sym)
    message(FATAL_ERROR "semihosting in ${ELF}: ${calls} ${sym}")
endif()
message("no semihosting instruction or symbol")
