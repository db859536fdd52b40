# libFuzzer targets (configure with the `fuzz` preset: clang, -DKINELOG_FUZZ=ON). Each
# fuzz/fuzz_<name>.cpp becomes build-fuzz/bin/fuzz_<name>, linked with the host
# library. The code under test is compiled with coverage instrumentation and ASan/UBSan
# so that the fuzzer is guided through it and any memory error stops the run.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "KINELOG_FUZZ needs clang (use the fuzz preset)")
endif()

set(KINELOG_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
# kinelog_fwapp: the firmware's USB stack and protocol link (fuzz_usb_request).
foreach(lib kinelog_common kinelog_host kinelog_fwapp)
    target_compile_options(${lib} PRIVATE ${KINELOG_FUZZ_FLAGS})
endforeach()

file(GLOB KINELOG_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${KINELOG_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE kinelog_host kinelog_fwapp kinelog_warnings)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined
                                           -fno-sanitize-recover=undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
