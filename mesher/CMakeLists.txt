# Scene reader and FDEM topology (no CGAL or gmsh: tests and tools can build models from their own meshes).
add_library(hfdem_topology STATIC src/scene.cpp src/dfn.cpp src/topology.cpp)
target_include_directories(hfdem_topology PUBLIC src)
target_link_libraries(hfdem_topology PUBLIC hfdem_model tomlplusplus::tomlplusplus)

# DFN insertion (CGAL) and meshing (gmsh).
add_library(hfdem_mesher STATIC src/geometry.cpp src/meshing.cpp)
target_include_directories(hfdem_mesher PUBLIC src ${GMSH_INCLUDE_DIR})
target_link_libraries(hfdem_mesher PUBLIC hfdem_topology CGAL::CGAL ${GMSH_LIBRARY})

add_executable(hfdem-mesh src/main.cpp)
target_link_libraries(hfdem-mesh PRIVATE hfdem_mesher)
# Installed binaries keep the runpath to libraries outside the system dirs (HDF5, VTK).
set_target_properties(hfdem-mesh PROPERTIES INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS hfdem-mesh RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
