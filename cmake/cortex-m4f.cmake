# CPU and code-generation flags for the Cortex-M4F target.
#
# -ffp-contract=off: GCC would otherwise fuse a * b + c into the FPU's VFMA (one rounding
# instead of two), so float results of common/ would differ between the target and the
# x86-64 host, which has no FMA in its baseline; tests/common/test_platform.cpp pins it.
set(KINELOG_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(KINELOG_TARGET_COMMON "${KINELOG_CPU_FLAGS} -ffunction-sections -fdata-sections -ffp-contract=off")
set(CMAKE_C_FLAGS_INIT "${KINELOG_TARGET_COMMON}")
set(CMAKE_CXX_FLAGS_INIT
    "${KINELOG_TARGET_COMMON} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${KINELOG_CPU_FLAGS} -x assembler-with-cpp")
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${KINELOG_CPU_FLAGS} -Wl,--gc-sections -Wl,--print-memory-usage")
