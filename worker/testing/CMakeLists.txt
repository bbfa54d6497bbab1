# The analytic test model (docs/analytic_model.md) and the test workers that
# offer it besides the built-in models. Built with the tests or the
# benchmarks; never installed, so production workers do not offer it.
add_library(rotortrim_analytic_test_model STATIC analytic_test_model.cc)
rotortrim_include_root(rotortrim_analytic_test_model worker/testing)
target_link_libraries(rotortrim_analytic_test_model PUBLIC rotortrim_models)

# trim-worker + the analytic model (trimd --worker-binary .../trim-worker-test).
add_executable(trim-worker-test trim_worker_test_main.cc)
target_link_libraries(trim-worker-test PRIVATE rotortrim_worker_main rotortrim_analytic_test_model)

# trim-eval + the analytic model (an external solver's command in tests).
add_executable(trim-eval-test trim_eval_test_main.cc)
target_link_libraries(trim-eval-test PRIVATE rotortrim_trim_eval rotortrim_analytic_test_model)
