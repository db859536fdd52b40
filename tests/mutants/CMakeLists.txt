# The mutation check (docs/testing.md "Mutation check"): each mutant is one production
# source compiled again with one fault switched on by a KINELOG_MUTANT_* definition (the
# one-line #ifdef beside the code it breaks), linked with the one test file that must
# catch it. Its ctest (label "mutant") builds it (not part of `all`: a static_assert in
# the test may kill it at compile time), runs the named tests on the mutant, which must
# fail, and on the normal build's test executable, which must pass, and prints which test
# killed the mutant. Not under the sanitizers: the asan preset would only repeat it.
if(KINELOG_SANITIZE)
    return()
endif()

# kinelog_mutant(NAME DEFINE <macro> FAULT <text> KIND gtest|ktest CONTROL <target>
#                FILTER <tests> SOURCES <files> [LIBS <targets>])
function(kinelog_mutant name)
    cmake_parse_arguments(M "" "DEFINE;FAULT;KIND;CONTROL;FILTER" "SOURCES;LIBS" ${ARGN})
    set(target kinelog_mutant_${name})
    add_executable(${target} EXCLUDE_FROM_ALL ${M_SOURCES})
    target_compile_definitions(${target} PRIVATE ${M_DEFINE}
        KINELOG_SHARED_DATA="${KINELOG_SHARED_DATA}"
        KINELOG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
    target_link_libraries(${target} PRIVATE ${M_LIBS} kinelog_warnings)
    target_compile_options(${target} PRIVATE -g0)  # no debug information: half the compile
    add_test(NAME mutant.${name}
             COMMAND ${CMAKE_COMMAND} -DNAME=${name} -DFAULT=${M_FAULT} -DKIND=${M_KIND}
                     -DFILTER=${M_FILTER} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DTARGET=${target}
                     -DMUTANT=$<TARGET_FILE:${target}>
                     -DCONTROL=$<TARGET_FILE:${M_CONTROL}>
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/run_mutant.cmake)
    # One build at a time in the build directory: ninja does not share it.
    set_tests_properties(mutant.${name} PROPERTIES LABELS "mutant;host"
                         RESOURCE_LOCK kinelog_build_dir TIMEOUT 300)
endfunction()

set(T ${KINELOG_ROOT}/tests)
set(ktest_main ${T}/runner/host_main.cpp)

kinelog_mutant(crc_init DEFINE KINELOG_MUTANT_CRC_INIT
    FAULT "CRC-32C register starts at 0 instead of 0xFFFFFFFF (common/include/kinelog/crc.hpp)"
    KIND ktest CONTROL kinelog_common_tests FILTER "crc32c."
    SOURCES ${ktest_main} ${T}/common/test_crc.cpp LIBS kinelog_ktest kinelog_common)

kinelog_mutant(sosfiltfilt_even DEFINE KINELOG_MUTANT_SOSFILTFILT_EVEN
    FAULT "sosfiltfilt pads the head by even instead of odd extension (common/include/kinelog/dsp.hpp)"
    KIND ktest CONTROL kinelog_common_tests FILTER "dsp.sosfiltfilt"
    SOURCES ${ktest_main} ${T}/common/test_dsp.cpp ${KINELOG_ROOT}/common/src/dsp.cpp
    LIBS kinelog_ktest)
target_include_directories(kinelog_mutant_sosfiltfilt_even PRIVATE ${KINELOG_ROOT}/common/include)

kinelog_mutant(sector_crc DEFINE KINELOG_MUTANT_SECTOR_CRC
    FAULT "sector header CRC not checked (common/src/logfmt.cpp decode_sector_header)"
    KIND gtest CONTROL kinelog_host_tests FILTER "LogSectors.*"
    SOURCES ${KINELOG_ROOT}/common/src/logfmt.cpp ${T}/host/test_log_sectors.cpp
    LIBS GTest::gtest_main kinelog_host_formats)

kinelog_mutant(erased_header_only DEFINE KINELOG_MUTANT_ERASED_HEADER_ONLY
    FAULT "a sector with an erased header counted as erased whatever its body holds (host/formats/src/log_decoder.cpp)"
    KIND gtest CONTROL kinelog_host_tests FILTER "LogSectors.*"
    SOURCES ${KINELOG_ROOT}/host/formats/src/log_decoder.cpp ${T}/host/test_log_sectors.cpp
    LIBS GTest::gtest_main kinelog_host_formats)

kinelog_mutant(reclaimed_is_damage DEFINE KINELOG_MUTANT_RECLAIMED_IS_DAMAGE
    FAULT "half-erased pages of a sector being reclaimed counted as damaged pages (host/formats/src/log_decoder.cpp)"
    KIND gtest CONTROL kinelog_host_tests FILTER "LogSectors.*"
    SOURCES ${KINELOG_ROOT}/host/formats/src/log_decoder.cpp ${T}/host/test_log_sectors.cpp
    LIBS GTest::gtest_main kinelog_host_formats)

kinelog_mutant(gyro_offset_sign DEFINE KINELOG_MUTANT_GYRO_OFFSET_SIGN
    FAULT "calibration fit: the gyro offset's sign flipped (host/analysis/src/calibration_fit.cpp)"
    KIND gtest CONTROL kinelog_host_tests FILTER "Calibration.*"
    SOURCES ${KINELOG_ROOT}/host/analysis/src/calibration_fit.cpp ${T}/host/test_calibration.cpp
    LIBS GTest::gtest_main kinelog_host_analysis kinelog_sim Eigen3::Eigen)

kinelog_mutant(rms_n_minus_1 DEFINE KINELOG_MUTANT_RMS_N_MINUS_1
    FAULT "compare: RMS difference divided by n - 1 instead of n (host/analysis/src/compare.cpp)"
    KIND gtest CONTROL kinelog_host_tests FILTER "Metrics.*:Compare.*"
    SOURCES ${KINELOG_ROOT}/host/analysis/src/compare.cpp ${T}/host/test_compare.cpp
    LIBS GTest::gtest_main kinelog_host_analysis nlohmann_json::nlohmann_json)

kinelog_mutant(cmc_within DEFINE KINELOG_MUTANT_CMC_WITHIN
    FAULT "compare: CMC's within-frame variance over T x M instead of T x (M - 1) (host/analysis/src/compare.cpp)"
    KIND gtest CONTROL kinelog_host_tests FILTER "Metrics.*:Compare.*"
    SOURCES ${KINELOG_ROOT}/host/analysis/src/compare.cpp ${T}/host/test_compare.cpp
    LIBS GTest::gtest_main kinelog_host_analysis nlohmann_json::nlohmann_json)

kinelog_mutant(frame_centre_sign DEFINE KINELOG_MUTANT_FRAME_CENTRE_SIGN
    FAULT "exported sync edges: the 5.3125 ms frame-centre offset added instead of subtracted (host/analysis/src/session_sync.cpp)"
    KIND gtest CONTROL kinelog_host_tests FILTER "SyncEdgeTime.*"
    SOURCES ${KINELOG_ROOT}/host/analysis/src/session_sync.cpp ${T}/host/test_sync_edge_time.cpp
    LIBS GTest::gtest_main kinelog_host_analysis)

kinelog_mutant(read_ahead_one DEFINE KINELOG_MUTANT_READ_AHEAD_ONE
    FAULT "download: no read-ahead, the next chunk read only once the last one has left (firmware/app/src/usb_link.cpp)"
    KIND gtest CONTROL kinelog_sim_tests FILTER "UsbReadAhead.*"
    SOURCES ${KINELOG_ROOT}/firmware/app/src/usb_link.cpp ${T}/sim/test_usb_bus.cpp
    LIBS GTest::gtest_main kinelog_sim)
