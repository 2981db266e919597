# The model schema, model I/O and the error type, shared by hfdem-mesh, hfdem-solve and hfdem-post.
add_library(hfdem_model STATIC src/h5file.cpp src/model_io.cpp src/xdmf.cpp)
target_include_directories(hfdem_model PUBLIC src ${HDF5_INCLUDE_DIRS})
target_link_libraries(hfdem_model PUBLIC ${HDF5_C_LIBRARIES})
