cmake_minimum_required(VERSION 3.24)

# CUDA: on when nvcc is found (HFDEM_ENABLE_CUDA=AUTO), off with -DHFDEM_ENABLE_CUDA=OFF.
set(HFDEM_ENABLE_CUDA AUTO CACHE STRING "Build the CUDA backend: AUTO, ON or OFF")
set(HFDEM_CUDA_ARCHITECTURES "90-real;90-virtual" CACHE STRING "CUDA architectures (sm_90 + PTX)")
option(HFDEM_WERROR "Treat warnings as errors" OFF)
# nvcc contracts a*b+c into FMAs by default; the CPU build (x86-64 baseline) never does. Off: CUDA rounds as
# the CPU does, so the backends agree to the last bits where the kernels allow (docs/performance.md).
option(HFDEM_CUDA_FMA "Let nvcc contract multiply-adds into FMA instructions" OFF)
option(HFDEM_SANITIZE "Build with ASan and UBSan" OFF)
option(HFDEM_FUZZ "Build the libFuzzer targets (clang)" OFF)

# -DHFDEM_CUDA=OFF (or ON) is accepted as a short form of HFDEM_ENABLE_CUDA.
if(DEFINED HFDEM_CUDA)
  set(HFDEM_ENABLE_CUDA ${HFDEM_CUDA} CACHE STRING "Build the CUDA backend: AUTO, ON or OFF" FORCE)
  unset(HFDEM_CUDA CACHE)
endif()
if(HFDEM_ENABLE_CUDA STREQUAL "AUTO")
  if(NOT CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
  if(CMAKE_CUDA_COMPILER)
    set(HFDEM_CUDA ON)
  else()
    set(HFDEM_CUDA OFF)
  endif()
else()
  set(HFDEM_CUDA ${HFDEM_ENABLE_CUDA})
  if(HFDEM_CUDA AND NOT CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
    set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
  endif()
endif()
if(HFDEM_CUDA)
  # Must be set before the first target is created.
  set(CMAKE_CUDA_ARCHITECTURES ${HFDEM_CUDA_ARCHITECTURES})
endif()

project(hfdem VERSION 0.1.0 LANGUAGES C CXX)
include(GNUInstallDirs)
if(HFDEM_CUDA)
  enable_language(CUDA)
  set(CMAKE_CUDA_STANDARD 17)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
endif()
message(STATUS "hfdem: CUDA backend ${HFDEM_CUDA}")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)
if(HFDEM_WERROR)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Werror>)
endif()
if(HFDEM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HFDEM_SANITIZE)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fsanitize=address,undefined>
                      $<$<COMPILE_LANGUAGE:CXX>:-fno-omit-frame-pointer>)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
set(HDF5_PREFER_PARALLEL FALSE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CGAL REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# VTK: ParaView's own (paraview-dev), since Debian's python3-paraview conflicts with libvtk9-dev.
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML
             HINTS /usr/lib/x86_64-linux-gnu/cmake/paraview-5.11/vtk)
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)

add_subdirectory(model)
add_subdirectory(solver)
add_subdirectory(mesher)
add_subdirectory(post)

# Install: the three tools (bin/), the pvpython scripts (share/hfdem/), the docs (share/doc/hfdem/).
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

enable_testing()
find_package(GTest REQUIRED)
add_subdirectory(tests)
