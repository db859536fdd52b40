#include <cstdio>

#include "kinelog/version.hpp"
#include "verb.hpp"

namespace {
int run_version(int, char**) {
    std::printf("kinelog-sim %s\n", kinelog::kVersionString);
    return 0;
}
}  // namespace

KINELOG_VERB("version", "print the version of the simulator", run_version);
