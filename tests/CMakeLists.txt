# Unit tests beside each core, then service tests with real processes.
# ctest labels (each directory sets its own; ctest -L LABEL runs them):
#   unit      pure logic, no processes: the engine, converters, parser,
#             store, worker pool (ctest -L unit: seconds)
#   physics   the aerodynamic models against closed forms and published data
#   service   real trimd, mpirun workers, SQLite files, Slurm on loopback
#   slurm     the one-node Slurm cluster's tests (scripts/slurm-local)
#   openfoam  real OpenFOAM runs (skipped where OpenFOAM is not installed)
#   slow      tests of 10 s or more on 2 cores (ctest -LE slow leaves them out)
#   fuzz      the libFuzzer targets (scripts/fuzz, build-fuzz/)

# Sets labels (several) on the tests gtest_discover_tests listed in the
# variable `test_list` (its TEST_LIST): its PROPERTIES take one value each.
function(rotortrim_label_discovered test_list)
  set(file ${CMAKE_CURRENT_BINARY_DIR}/${test_list}_labels.cmake)
  file(WRITE ${file} "set_tests_properties(\${${test_list}} PROPERTIES LABELS \"${ARGN}\")\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${file})
endfunction()
# Tests may include any header of the tree (their helpers, internals); the
# libraries see only their own and their dependencies' (include_root.cmake).
include_directories(${PROJECT_SOURCE_DIR})
add_subdirectory(core)
# A library's include root refuses the headers of libraries it does not
# depend on (include_roots.cmake compiles probes with each one's flags).
add_test(NAME include_roots_refuse_wrong_arrows
  COMMAND ${CMAKE_COMMAND} -DCOMMANDS=${CMAKE_BINARY_DIR}/compile_commands.json
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/include_roots
    -P ${CMAKE_CURRENT_SOURCE_DIR}/include_roots.cmake)
set_tests_properties(include_roots_refuse_wrong_arrows PROPERTIES LABELS unit)
# trimd and trimctl link no model numerics (nm; see no_model_numerics.cmake).
foreach(binary trimd trimctl)
  add_test(NAME ${binary}_links_no_model_numerics
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DBINARY=$<TARGET_FILE:${binary}>
      -P ${CMAKE_CURRENT_SOURCE_DIR}/no_model_numerics.cmake)
  set_tests_properties(${binary}_links_no_model_numerics PROPERTIES LABELS unit)
endforeach()
add_subdirectory(trim)
add_subdirectory(aero)
add_subdirectory(client)
add_subdirectory(convert)
add_subdirectory(worker)
add_subdirectory(store)
add_subdirectory(rpc)
add_subdirectory(integration)
add_subdirectory(openfoam)
