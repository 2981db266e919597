# GoogleTest suites, one folder per executable; CTest labels: unit, module, smoke.
include(GoogleTest)

# Scenes and helper files used by the tests.
set(HFDEM_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(HFDEM_BIN_DIR ${CMAKE_BINARY_DIR}/bin)

function(hfdem_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE HFDEM_TEST_DATA="${HFDEM_TEST_DATA}"
                                             HFDEM_BIN_DIR="${HFDEM_BIN_DIR}")
  # Passive OpenMP waits: ctest -j runs several multi-threaded tests on few cores.
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ENVIRONMENT OMP_WAIT_POLICY=PASSIVE
                       DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(mesher)
add_subdirectory(solver)
add_subdirectory(post)
add_subdirectory(cli)
add_subdirectory(docs)
add_subdirectory(bench)
add_subdirectory(install)
add_subdirectory(sweep)
if(HFDEM_FUZZ)
  add_subdirectory(fuzz)
endif()

# Hard-physics stability suite: the CI subset here (`make stability` runs every scene).
add_test(NAME stability_quick COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/stability/run.py --quick
         --bin ${HFDEM_BIN_DIR} --out ${CMAKE_BINARY_DIR}/stability-quick)
set_tests_properties(stability_quick PROPERTIES LABELS stability RUN_SERIAL TRUE)

# make accuracy's machinery (QUICK=1): two cases, each knob's quick values; fails on a run without metrics.
add_test(NAME accuracy_quick COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/cases/accuracy.py --quick
         --out ${CMAKE_BINARY_DIR}/accuracy-quick)
set_tests_properties(accuracy_quick PROPERTIES LABELS smoke RUN_SERIAL TRUE)

# Every case's check (mesh, solve, post, reference) runs in CI, except a case whose folder holds
# NOT_IN_CI: its first line says why (a check that does not pass yet, or is too long for CI).
file(GLOB case_makefiles ${CMAKE_SOURCE_DIR}/cases/*/Makefile)
foreach(mk ${case_makefiles})
  get_filename_component(case_dir ${mk} DIRECTORY)
  get_filename_component(case_name ${case_dir} NAME)
  if(EXISTS ${case_dir}/NOT_IN_CI)
    file(STRINGS ${case_dir}/NOT_IN_CI why LIMIT_COUNT 1)
    message(STATUS "case ${case_name} is not in CI: ${why}")
    continue()
  endif()
  add_test(NAME case_${case_name} COMMAND make -s -C ${case_dir} check SKIP_BUILD=1)
  set_tests_properties(case_${case_name} PROPERTIES LABELS smoke RUN_SERIAL TRUE)
endforeach()
# The mesh must not steer a crack grown anywhere: hf-nf-90 without its natural fractures runs straight.
add_test(NAME case_hf-nf-control COMMAND make -s -C ${CMAKE_SOURCE_DIR}/cases/hf-nf-90 control SKIP_BUILD=1)
set_tests_properties(case_hf-nf-control PROPERTIES LABELS smoke RUN_SERIAL TRUE)
