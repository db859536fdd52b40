# One mutant of the mutation check (tests/mutants/CMakeLists.txt, docs/testing.md):
#   cmake -DNAME= -DFAULT= -DKIND=gtest|ktest -DFILTER= -DBUILD_DIR= -DTARGET= -DMUTANT=
#         -DCONTROL= -P run_mutant.cmake
# The named tests must pass on the normal build (CONTROL); the mutant (TARGET, built
# here) must fail to build on a test's static_assert or fail those tests; every test
# that fails on the mutant is reported as one that killed it.
if(KIND STREQUAL "gtest")
    set(args --gtest_filter=${FILTER})
    set(fail_regex "\\[  FAILED  \\] ([A-Za-z0-9_./]+)( \\([0-9]+ ms\\))?\n")
else()
    set(args ${FILTER})
    set(fail_regex "\\[ FAIL \\] ([A-Za-z0-9_./]+)\n")
endif()

execute_process(COMMAND ${CONTROL} ${args} RESULT_VARIABLE control_rc OUTPUT_VARIABLE control_out
                ERROR_VARIABLE control_out)
if(NOT control_rc STREQUAL "0")
    message("${control_out}")
    message(FATAL_ERROR "mutant ${NAME}: the tests '${FILTER}' fail without the fault "
                        "(status ${control_rc}); the check proves nothing")
endif()

# The mutant is built here, so that a fault a test catches at compile time (a
# static_assert) counts as killed by it; any other build error is no proof.
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET}
                RESULT_VARIABLE build_rc OUTPUT_VARIABLE build_out ERROR_VARIABLE build_out)
string(ASCII 27 esc)
string(REGEX REPLACE "${esc}\\[[0-9;]*[mK]" "" build_out "${build_out}")  # colours
if(NOT build_rc STREQUAL "0")
    string(REGEX MATCHALL "[^ \n]*tests/[^ \n:]+:[0-9]+:[0-9]+: error: static assertion failed"
           asserts "${build_out}")
    if(NOT asserts)
        message("${build_out}")
        message(FATAL_ERROR "mutant ${NAME}: does not build, and not because a test's "
                            "static_assert caught it")
    endif()
    message("mutant ${NAME} (${FAULT})")
    foreach(a IN LISTS asserts)
        string(REGEX REPLACE "^.*(tests/[^:]+:[0-9]+):.*$" "\\1" where "${a}")
        message("  mutant ${NAME} killed by test ${where} (static_assert, at compile time)")
    endforeach()
    return()
endif()

execute_process(COMMAND ${MUTANT} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(rc STREQUAL "0")
    message("${out}")
    message(FATAL_ERROR "mutant ${NAME} SURVIVED: ${FAULT}; tests '${FILTER}' all pass")
endif()
string(REGEX MATCHALL "${fail_regex}" lines "${out}")
set(killers "")
foreach(line IN LISTS lines)
    string(REGEX REPLACE "${fail_regex}" "\\1" t "${line}")
    list(APPEND killers ${t})
endforeach()
list(REMOVE_DUPLICATES killers)
if(NOT killers)
    message("${out}")
    message(FATAL_ERROR "mutant ${NAME}: exited ${rc} without a failing test named "
                        "(a crash or a start-up error is no proof)")
endif()
message("mutant ${NAME} (${FAULT})")
foreach(t IN LISTS killers)
    message("  mutant ${NAME} killed by test ${t}")
endforeach()
# The first failing checks, as evidence.
if(KIND STREQUAL "gtest")
    string(REGEX MATCH "[^\n]*: Failure\n" first "${out}")
    string(FIND "${out}" "${first}" at)
    string(SUBSTRING "${out}" ${at} 600 evidence)
    string(REGEX REPLACE "\n\\[ +(FAILED|RUN|OK) +\\].*$" "" evidence "${evidence}")
    string(REGEX MATCHALL "[^\n]+" evidence "${evidence}")
else()
    string(REGEX MATCHALL "[^\n]*check failed[^\n]*" evidence "${out}")
endif()
list(LENGTH evidence n)
if(n GREATER 6)
    list(SUBLIST evidence 0 6 evidence)
endif()
foreach(e IN LISTS evidence)
    message("    ${e}")
endforeach()
