// Checks of the test harness itself: a check that cannot fail proves nothing, so the
// harness must report a failing check as a failure.
#include "ktest.hpp"

KTEST(ktest, comparisons_pass) {
    KEXPECT_EQ(2 + 2, 4);
    KEXPECT_NE(1, 2);
    KEXPECT_LT(1.0, 2.0);
    KEXPECT_NEAR(1.0, 1.0 + 1e-12, 1e-9);
}

KTEST(ktest, describe_formats_values) {
    KEXPECT(__builtin_strcmp(ktest::describe(-42).text, "-42") == 0);
    KEXPECT(__builtin_strcmp(ktest::describe(0.5).text, "0.5") == 0);
}
