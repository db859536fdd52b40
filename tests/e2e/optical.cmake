# Command-line tests of the optical side: kinelog reference and kinelog compare.
kinelog_add_cli_test(NAME cli.reference.help COMMAND kinelog reference --help
    EXPECT_EXIT 0 EXPECT_OUTPUT "--max-gap")
kinelog_add_cli_test(NAME cli.compare.help COMMAND kinelog compare --help
    EXPECT_EXIT 0 EXPECT_OUTPUT "--align-on")
# The real C3D file straight through both verbs: a file compared with itself.
add_test(NAME cli.reference.c3d
    COMMAND kinelog reference ${KINELOG_SHARED_DATA}/c3d/qualisys-gait.c3d
            -o ${CMAKE_CURRENT_BINARY_DIR}/qualisys-reference.csv)
set_tests_properties(cli.reference.c3d PROPERTIES FIXTURES_SETUP qualisys_reference)
kinelog_add_cli_test(NAME cli.compare.self
    COMMAND kinelog compare ${CMAKE_CURRENT_BINARY_DIR}/qualisys-reference.csv
            ${CMAKE_CURRENT_BINARY_DIR}/qualisys-reference.csv
    EXPECT_EXIT 0 EXPECT_OUTPUT "knee\\.angle +rad +340 +0 +0 +1\\.0000")
set_tests_properties(cli.compare.self PROPERTIES FIXTURES_REQUIRED qualisys_reference)
kinelog_add_cli_test(NAME cli.reference.missing_file COMMAND kinelog reference no-such-markers.csv
    EXPECT_EXIT 1 EXPECT_OUTPUT "no-such-markers\\.csv: cannot open file")
# A misspelt quantity on two valid kinematics files: a usage error naming it, nothing else.
kinelog_add_cli_test(NAME cli.compare.bad_quantity
    COMMAND kinelog compare -q knee.angel ${CMAKE_CURRENT_BINARY_DIR}/qualisys-reference.csv
            ${CMAKE_CURRENT_BINARY_DIR}/qualisys-reference.csv
    EXPECT_EXIT 2 EXPECT_OUTPUT "'knee\\.angel' is not a kinematics column")
set_tests_properties(cli.compare.bad_quantity PROPERTIES FIXTURES_REQUIRED qualisys_reference)
# -q is repeatable: each one adds a quantity (it was refused as given twice).
kinelog_add_cli_test(NAME cli.compare.repeated_quantity
    COMMAND kinelog compare -q shank.angle -q thigh.angle
            ${CMAKE_CURRENT_BINARY_DIR}/qualisys-reference.csv
            ${CMAKE_CURRENT_BINARY_DIR}/qualisys-reference.csv
    EXPECT_EXIT 0 EXPECT_OUTPUT "shank\\.angle +rad +340 .*thigh\\.angle +rad +340 ")
set_tests_properties(cli.compare.repeated_quantity PROPERTIES FIXTURES_REQUIRED qualisys_reference)
