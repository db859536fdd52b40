// Host runner of the portable ktest tests: the same cases the firmware self-test
// image runs on the Cortex-M4. Optional argument: a substring filter.
#include "ktest.hpp"

int main(int argc, char** argv) {
    const ktest::Summary s = ktest::run_all(argc > 1 ? argv[1] : nullptr);
    return s.failed == 0 && s.passed > 0 ? 0 : 1;
}
