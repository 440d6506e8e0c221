# Checks over the whole source tree (tests/tree/README.md).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME tree_include_arrows
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/include_arrows_test.py
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(tree_include_arrows PROPERTIES TIMEOUT 60)
