add_executable(worker_pool_test worker_pool_test.cc)
target_link_libraries(worker_pool_test PRIVATE rotortrim_rpc GTest::gmock GTest::gtest_main)
add_test(NAME worker_pool_test COMMAND worker_pool_test)
