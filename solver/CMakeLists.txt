set(solver_sources src/state.cpp src/mechanics_setup.cpp src/modules/contact_search.cpp src/steady.cpp src/modules/fracture_implicit.cpp src/results_io.cpp src/progress.cpp src/stop.cpp
    src/backend/backend_common.cpp src/backend/backend_cpu.cpp)
if(HFDEM_CUDA)
  list(APPEND solver_sources src/backend/backend_cuda.cu src/backend/backend_cuda_rt.cu)
  # nvcc's depfile comes back empty under Ninja here: list the headers so header edits rebuild the kernels.
  file(GLOB solver_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.hpp
       ${CMAKE_CURRENT_SOURCE_DIR}/src/kernels/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/src/modules/*.hpp
       ${CMAKE_CURRENT_SOURCE_DIR}/src/backend/*.hpp ${PROJECT_SOURCE_DIR}/model/src/*.hpp)
  set_source_files_properties(src/backend/backend_cuda.cu PROPERTIES OBJECT_DEPENDS "${solver_headers}")
else()
  list(APPEND solver_sources src/backend/backend_nocuda.cpp src/backend/backend_cuda_stub.cpp)
endif()
add_library(hfdem_solver STATIC ${solver_sources})
target_include_directories(hfdem_solver PUBLIC src)
target_link_libraries(hfdem_solver PUBLIC hfdem_model OpenMP::OpenMP_CXX Eigen3::Eigen)
if(HFDEM_CUDA)
  target_compile_definitions(hfdem_solver PUBLIC HFDEM_HAVE_CUDA=1)
  target_compile_options(hfdem_solver PRIVATE
    $<$<COMPILE_LANGUAGE:CUDA>:--extended-lambda --expt-relaxed-constexpr -lineinfo -Xcompiler=-fopenmp>)
  set_target_properties(hfdem_solver PROPERTIES CUDA_SEPARABLE_COMPILATION OFF)
  if(NOT HFDEM_CUDA_FMA)
    target_compile_options(hfdem_solver PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-fmad=false>)
  endif()
endif()

add_executable(hfdem-solve src/main.cpp)
target_link_libraries(hfdem-solve PRIVATE hfdem_solver)
# Installed binaries keep the runpath to libraries outside the system dirs (HDF5, VTK).
set_target_properties(hfdem-solve PROPERTIES INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS hfdem-solve RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
