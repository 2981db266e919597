# hfdem-post: field table, sampling, loads and VTK layouts on results written by the solver's writer.
hfdem_test(test_results module test_results.cpp)
target_include_directories(test_results PRIVATE ${CMAKE_SOURCE_DIR}/tests/solver)  # grid_model.hpp, temp_dir.hpp
target_link_libraries(test_results PRIVATE hfdem_post hfdem_solver hfdem_topology)

# hfdem-post fractures: hydraulic fracture wings, half-length, aperture, broken length; the CLI's CSV.
hfdem_test(test_fractures module test_fractures.cpp)
target_include_directories(test_fractures PRIVATE ${CMAKE_SOURCE_DIR}/tests/solver)  # grid_model.hpp, temp_dir.hpp
target_link_libraries(test_fractures PRIVATE hfdem_post hfdem_solver hfdem_topology)
add_dependencies(test_fractures hfdem-post)

# hfdem-post interaction: modes crossed/arrested/dilated/none on joint lattices and results files; the CLI.
hfdem_test(test_interaction module test_interaction.cpp)
target_include_directories(test_interaction PRIVATE ${CMAKE_SOURCE_DIR}/tests/solver)  # grid_model.hpp, temp_dir.hpp
target_link_libraries(test_interaction PRIVATE hfdem_post hfdem_solver hfdem_topology)
add_dependencies(test_interaction hfdem-post)

# The XDMF companion end to end (mesh, solve, post xdmf): its structure against the HDF5 datasets; and in
# ParaView's XDMF readers (pvpython; skipped without it, or without h5py).
add_test(NAME xdmf_companion COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_xdmf.py
         --bin ${HFDEM_BIN_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/xdmf)
add_test(NAME xdmf_paraview COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_xdmf.py --paraview
         --bin ${HFDEM_BIN_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/xdmf-paraview)
set_tests_properties(xdmf_companion xdmf_paraview PROPERTIES LABELS smoke SKIP_RETURN_CODE 77
                     ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)

# post/render_cracks.py under pvbatch on a small growth run: the picture's three panels, the frames, a
# missing series (skipped without pvbatch or xvfb-run, as in CI).
add_test(NAME render_cracks COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_render.py
         --bin ${HFDEM_BIN_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/render)
set_tests_properties(render_cracks PROPERTIES LABELS smoke SKIP_RETURN_CODE 77 ENVIRONMENT OMP_WAIT_POLICY=PASSIVE)
