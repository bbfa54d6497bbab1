set_property(DIRECTORY PROPERTY LABELS unit)
add_executable(worker_evaluate_test evaluate_test.cc)
target_link_libraries(worker_evaluate_test PRIVATE rotortrim_worker rotortrim_analytic_test_model
  GTest::gmock GTest::gtest_main)
add_test(NAME worker_evaluate_test COMMAND worker_evaluate_test)

add_executable(model_registry_test model_registry_test.cc)
target_link_libraries(model_registry_test PRIVATE rotortrim_evaluate rotortrim_analytic_test_model
  GTest::gmock GTest::gtest_main)
add_test(NAME model_registry_test COMMAND model_registry_test)

add_executable(external_solver_test external_solver_test.cc)
target_link_libraries(external_solver_test PRIVATE rotortrim_worker GTest::gmock GTest::gtest_main)
add_test(NAME external_solver_test COMMAND external_solver_test)

add_executable(allocation_end_test allocation_end_test.cc)
target_link_libraries(allocation_end_test PRIVATE rotortrim_worker GTest::gmock GTest::gtest_main)
add_test(NAME allocation_end_test COMMAND allocation_end_test)
