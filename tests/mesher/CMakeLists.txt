# Mesher tests: scene parsing (unit) and PSLG -> gmsh -> topology (module).
hfdem_test(test_mesher_scene unit test_scene.cpp)
target_link_libraries(test_mesher_scene PRIVATE hfdem_mesher GTest::gmock)

hfdem_test(test_mesher_topology module test_topology.cpp)
target_link_libraries(test_mesher_topology PRIVATE hfdem_mesher GTest::gmock)

hfdem_test(test_hard_geometry module test_hard_geometry.cpp)
target_link_libraries(test_hard_geometry PRIVATE hfdem_mesher)

hfdem_test(test_mesher_dfn unit test_dfn.cpp)
target_link_libraries(test_mesher_dfn PRIVATE hfdem_mesher GTest::gmock)
add_dependencies(test_mesher_dfn hfdem-mesh)
