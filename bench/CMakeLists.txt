# Micro-benchmarks (Google Benchmark).
add_executable(actuator_bench actuator_bench.cc)
target_include_directories(actuator_bench PRIVATE ${PROJECT_SOURCE_DIR})
# The coaxial-trim benchmark reads the shipped case file and runs the trim engine.
target_link_libraries(actuator_bench PRIVATE rotortrim_casefile rotortrim_convert rotortrim_trim
  rotortrim_aero benchmark::benchmark)
target_compile_definitions(actuator_bench PRIVATE ROTORTRIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# End-to-end service throughput and store query speed (a program printing figures).
add_executable(service_bench service_bench.cc)
target_include_directories(service_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(service_bench PRIVATE rotortrim_store rotortrim_proto rotortrim_access_token
  gRPC::grpc++
  SQLite::SQLite3)
# Its workers are trim-worker-test (the analytic model).
target_compile_definitions(service_bench PRIVATE TRIMD_PATH="$<TARGET_FILE:trimd>"
  WORKER_TEST_PATH="$<TARGET_FILE:trim-worker-test>")
add_dependencies(service_bench trimd trim-worker-test)

# Two-layer trim on the pure models, for the Jacobian-policy counts (a program
# printing figures).
add_executable(two_layer_bench two_layer_bench.cc)
target_include_directories(two_layer_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(two_layer_bench PRIVATE rotortrim_casefile rotortrim_convert rotortrim_trim
  rotortrim_aero Threads::Threads)

# Unsteady free-wake model: kernel throughput, scaling, case 5.21 wall time (prints figures).
add_executable(unsteady_bench unsteady_bench.cc)
target_include_directories(unsteady_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(unsteady_bench PRIVATE rotortrim_aero Threads::Threads)

# Per-evaluation overhead of the external-solver protocol (prints figures).
add_executable(external_bench external_bench.cc)
target_include_directories(external_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(external_bench PRIVATE rotortrim_worker rotortrim_analytic_test_model)
add_dependencies(external_bench trim-eval-test)

# A shared trimd under load with a worker kill and a garbage client; checks
# the store and prints latency and peak RSS (a program, docs/performance.md).
add_executable(load_bench load_bench.cc)
target_include_directories(load_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(load_bench PRIVATE rotortrim_proto gRPC::grpc++ SQLite::SQLite3 Threads::Threads)
target_compile_definitions(load_bench PRIVATE TRIMD_PATH="$<TARGET_FILE:trimd>"
  WORKER_TEST_PATH="$<TARGET_FILE:trim-worker-test>")
add_dependencies(load_bench trimd trim-worker-test)

# The store on 1,000,000 evaluations: flight-condition range queries and
# bytes per evaluation (Google Benchmark; docs/store.md, "Query speed and size").
add_executable(store_bench store_bench.cc)
target_include_directories(store_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(store_bench PRIVATE rotortrim_store SQLite::SQLite3 benchmark::benchmark)

# An evaluation's content key, and its catalogue-driven clearing of Newton settings.
add_executable(content_key_bench content_key_bench.cc)
target_include_directories(content_key_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(content_key_bench PRIVATE rotortrim_store rotortrim_convert benchmark::benchmark)
