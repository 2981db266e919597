# Parameter sweeps (studies/, docs/studies.md): make sweep locally, and make sweep-slurm / sweep-array on a
# one-node Slurm that the test starts and stops itself (root; skipped without root or the Slurm binaries).
set(sweep_dir ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME sweep_local COMMAND bash ${sweep_dir}/test_local.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
add_test(NAME sweep_slurm COMMAND bash ${sweep_dir}/test_slurm.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} slurm)
add_test(NAME sweep_slurm_array COMMAND bash ${sweep_dir}/test_slurm.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} array)
set_tests_properties(sweep_local sweep_slurm sweep_slurm_array PROPERTIES LABELS smoke RUN_SERIAL TRUE
                     SKIP_RETURN_CODE 77 TIMEOUT 900)
