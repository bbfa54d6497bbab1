set_property(DIRECTORY PROPERTY LABELS unit)
add_executable(worker_pool_test worker_pool_test.cc)
target_link_libraries(worker_pool_test PRIVATE rotortrim_rpc GTest::gmock GTest::gtest_main)
add_test(NAME worker_pool_test COMMAND worker_pool_test)

add_executable(event_log_test event_log_test.cc)
target_link_libraries(event_log_test PRIVATE rotortrim_log nlohmann_json::nlohmann_json
  GTest::gtest_main)
add_test(NAME event_log_test COMMAND event_log_test)

# The job manager with a real store and pool and in-process scripted workers.
add_executable(job_manager_test job_manager_test.cc)
target_link_libraries(job_manager_test PRIVATE rotortrim_rpc GTest::gtest_main)
add_test(NAME job_manager_test COMMAND job_manager_test)

add_executable(credential_files_test credential_files_test.cc)
target_link_libraries(credential_files_test PRIVATE rotortrim_rpc GTest::gtest_main)
add_test(NAME credential_files_test COMMAND credential_files_test)
