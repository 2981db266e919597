add_library(hfdem_post STATIC src/results.cpp src/loads.cpp src/fractures.cpp src/interaction.cpp
            src/vtk_series.cpp)
target_include_directories(hfdem_post PUBLIC src)
target_link_libraries(hfdem_post PUBLIC hfdem_model ${VTK_LIBRARIES})

add_executable(hfdem-post src/main.cpp)
target_link_libraries(hfdem-post PRIVATE hfdem_post)
# Installed binaries keep the runpath to libraries outside the system dirs (HDF5, VTK).
set_target_properties(hfdem-post PROPERTIES INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS hfdem-post RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The pvpython scripts (render_pressure.py, ...) go to share/hfdem/.
file(GLOB hfdem_post_scripts CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.py)
install(FILES ${hfdem_post_scripts} DESTINATION ${CMAKE_INSTALL_DATADIR}/hfdem)
