#include "kinelog/version.hpp"

static_assert(kinelog::kVersionMajor == 0, "update docs/ when the major version changes");
