# Command-line behaviour of the three executables: error lines, exit codes, no half-written outputs.
hfdem_test(test_cli smoke test_cli.cpp)
target_link_libraries(test_cli PRIVATE GTest::gmock)
add_dependencies(test_cli hfdem-mesh hfdem-solve hfdem-post)

hfdem_test(test_signals smoke test_signals.cpp)
target_link_libraries(test_signals PRIVATE hfdem_model)
add_dependencies(test_signals hfdem-mesh hfdem-solve hfdem-post)
