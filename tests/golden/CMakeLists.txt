# common/ numbers and DSP: the committed golden headers are what their scripts produce with
# Debian's numpy/scipy (so a hand edit of a golden value, or a script change without
# regenerating, fails here as well as in the golden tests themselves). The text must be the
# same and the numbers equal to a few units of the last place (compare_golden.py): scipy's
# results differ in the last bits between BLAS/LAPACK implementations and processors.
foreach(table dsp fixed)
    if(NOT KINELOG_NUMPY_SCIPY)
        kinelog_add_skipped_tests(REASON "${KINELOG_NUMPY_SCIPY_MISSING}" TESTS golden.${table}.reproducible)
    else()
        set(generated ${CMAKE_BINARY_DIR}/golden-check/${table}_golden.hpp)
        add_test(NAME golden.${table}.reproducible
            COMMAND sh -c "\"$1\" \"$2\" \"$3\" && \"$1\" \"$4\" \"$5\" \"$3\"" golden-check
                ${KINELOG_DEBIAN_PYTHON3} ${KINELOG_ROOT}/tests/golden/make_${table}_golden.py
                ${generated} ${KINELOG_ROOT}/tests/golden/compare_golden.py
                ${KINELOG_ROOT}/tests/common/golden/${table}_golden.hpp)
    endif()
    set_tests_properties(golden.${table}.reproducible PROPERTIES LABELS "common;golden")
endforeach()
