# Command-line basics of both programs.
add_test(NAME cli.kinelog.help COMMAND kinelog --help)
add_test(NAME cli.kinelog.unknown_verb COMMAND kinelog no-such-verb)
set_tests_properties(cli.kinelog.unknown_verb PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.kinelog-sim.help COMMAND kinelog-sim --help)
