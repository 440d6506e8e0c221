# Packaging and deployment (tests/deploy/README.md): the installed tree and a
# consumer of it, the Debian packages, the deploy/ files, buf lint of the
# wire contract.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# Both install the build tree (cmake --install, CPack): one at a time.
add_test(NAME deploy_install_consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer)
add_test(NAME deploy_deb_package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deb_package_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(deploy_install_consumer deploy_deb_package PROPERTIES
                     TIMEOUT 300 RESOURCE_LOCK locus_install
                     ENVIRONMENT "CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")

set(_programs)
foreach(program locus-server locus-bridge locus-console locus-load locus-planner locus-store)
  list(APPEND _programs "${program}=$<TARGET_FILE:${program}>")
endforeach()
add_test(NAME deploy_files
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/deploy_files_test.py
                 ${PROJECT_SOURCE_DIR}/deploy ${_programs})
set_tests_properties(deploy_files PROPERTIES TIMEOUT 120)

# buf from npm (deploy/install_buf.sh; Debian 12 has no buf package).
find_program(LOCUS_BUF buf HINTS /opt/locus-tools/node_modules/.bin)
if(LOCUS_BUF)
  add_test(NAME deploy_buf_lint COMMAND ${LOCUS_BUF} lint
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/proto)
else()
  add_test(NAME deploy_buf_lint
           COMMAND ${CMAKE_COMMAND} -E echo "buf not found: deploy/install_buf.sh installs it")
  set_tests_properties(deploy_buf_lint PROPERTIES WILL_FAIL ON)
endif()
set_tests_properties(deploy_buf_lint PROPERTIES TIMEOUT 60)
