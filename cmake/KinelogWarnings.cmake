# Host code builds warning-clean: these warnings are errors.
add_library(kinelog_warnings INTERFACE)
target_compile_options(kinelog_warnings INTERFACE
    -Wall -Wextra -Wconversion -Wshadow -Wdouble-promotion -Wfloat-equal -Werror)
