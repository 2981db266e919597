# Install smoke test: cmake --install into build/install-test, then the installed tools from a folder outside the tree.
add_test(NAME install_smoke
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_install.py
                 --cmake ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --prefix ${CMAKE_BINARY_DIR}/install-test
                 --source ${PROJECT_SOURCE_DIR})
set_tests_properties(install_smoke PROPERTIES LABELS smoke)
