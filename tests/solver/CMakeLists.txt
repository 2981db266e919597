hfdem_test(test_pore_flow unit test_pore_flow.cpp)
target_link_libraries(test_pore_flow PRIVATE hfdem_solver)

hfdem_test(test_pore_module module test_pore_module.cpp)
target_link_libraries(test_pore_module PRIVATE hfdem_solver hfdem_mesher hfdem_post)

hfdem_test(test_model_io unit test_model_io.cpp)
target_link_libraries(test_model_io PRIVATE hfdem_model hfdem_mesher)

# Carried to GPU machines: links only the solver, the topology builder and HDF5.
hfdem_test(test_backends module test_backends.cpp)
target_link_libraries(test_backends PRIVATE hfdem_solver hfdem_topology)

hfdem_test(test_fracture_flow module test_fracture_flow.cpp)
target_link_libraries(test_fracture_flow PRIVATE hfdem_solver hfdem_mesher hfdem_post)

hfdem_test(test_restart module test_restart.cpp)
target_link_libraries(test_restart PRIVATE hfdem_solver hfdem_mesher)

hfdem_test(test_mechanics module test_mechanics.cpp)
target_link_libraries(test_mechanics PRIVATE hfdem_solver hfdem_mesher)

hfdem_test(test_coupling module test_coupling.cpp)
target_link_libraries(test_coupling PRIVATE hfdem_solver hfdem_mesher)

hfdem_test(test_fracture_implicit unit test_fracture_implicit.cpp)
target_link_libraries(test_fracture_implicit PRIVATE hfdem_solver)
