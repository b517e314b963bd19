# exrmerge tests: the merge library (unit) and the program end to end (cli).
darkroom_add_gtest(merge_test LABELS unit SOURCES merge_test.cpp merge_checks_test.cpp LIBS darkroom_merge)
darkroom_add_gtest(exrmerge_cli_test LABELS cli SOURCES exrmerge_cli_test.cpp LIBS darkroom_merge)
add_dependencies(exrmerge_cli_test exrmerge)
darkroom_add_gtest(exrcompare_cli_test LABELS cli SOURCES exrcompare_cli_test.cpp LIBS darkroom_merge)
add_dependencies(exrcompare_cli_test exrcompare)
