# Benchmarks (make bench): not tests, they write tables.
add_executable(hfdem-bench-pore bench_pore.cpp)
target_link_libraries(hfdem-bench-pore PRIVATE hfdem_solver hfdem_topology)
add_executable(hfdem-bench-mech bench_mech.cpp)
target_link_libraries(hfdem-bench-mech PRIVATE hfdem_solver hfdem_topology)
add_executable(hfdem-bench-fracture bench_fracture.cpp)
target_link_libraries(hfdem-bench-fracture PRIVATE hfdem_solver)
