# Service tests: real trimd, mpirun trim-worker and trimctl processes.
add_executable(service_test service_test.cc)
target_include_directories(service_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(service_test PRIVATE rotortrim_proto gRPC::grpc++ SQLite::SQLite3
  nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(service_test PRIVATE TRIMD_PATH="$<TARGET_FILE:trimd>"
  TRIMCTL_PATH="$<TARGET_FILE:trimctl>" TRIM_EVAL_PATH="$<TARGET_FILE:trim-eval>"
  WORKER_PATH="$<TARGET_FILE:trim-worker>" WORKER_TEST_PATH="$<TARGET_FILE:trim-worker-test>"
  ROTORTRIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(service_test trimd trimctl trim-worker trim-worker-test trim-eval)
include(GoogleTest)
gtest_discover_tests(service_test PROPERTIES LABELS service TIMEOUT 300)

add_executable(fault_test fault_test.cc)
target_include_directories(fault_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fault_test PRIVATE rotortrim_proto gRPC::grpc++ SQLite::SQLite3
  GTest::gtest_main)
# Its workers are the test workers (the analytic model, worker/testing).
target_compile_definitions(fault_test PRIVATE TRIMD_PATH="$<TARGET_FILE:trimd>"
  WORKER_TEST_PATH="$<TARGET_FILE:trim-worker-test>" TRIMCTL_PATH="$<TARGET_FILE:trimctl>"
  TRIM_EVAL_TEST_PATH="$<TARGET_FILE:trim-eval-test>")
add_dependencies(fault_test trimd trim-worker-test trimctl trim-eval-test)
gtest_discover_tests(fault_test PROPERTIES LABELS service TIMEOUT 120)

# The shipped two-layer cases (5.21, the tilt rotor 5.31, Caradonna & Tung), in
# process (parser, validation, RunTrim, worker::Evaluate). One ctest entry per
# test, so they spread over ctest -j and each has its own timeout (the 5.31
# trim takes 12 s, about 10 minutes under the sanitizers).
add_executable(two_layer_case_test two_layer_case_test.cc)
target_include_directories(two_layer_case_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(two_layer_case_test PRIVATE rotortrim_casefile rotortrim_convert
  rotortrim_trim rotortrim_worker Threads::Threads GTest::gtest_main)
target_compile_definitions(two_layer_case_test PRIVATE ROTORTRIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(two_layer_case_test TEST_LIST two_layer_case_tests PROPERTIES TIMEOUT 1500)
rotortrim_label_discovered(two_layer_case_tests physics slow)

add_executable(sweep_service_test sweep_service_test.cc)
target_include_directories(sweep_service_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(sweep_service_test PRIVATE rotortrim_proto nlohmann_json::nlohmann_json
  GTest::gtest_main)
target_compile_definitions(sweep_service_test PRIVATE TRIMCTL_PATH="$<TARGET_FILE:trimctl>"
  TRIMD_PATH="$<TARGET_FILE:trimd>" TRIM_EVAL_PATH="$<TARGET_FILE:trim-eval>")
add_dependencies(sweep_service_test trimd trimctl trim-worker trim-eval)
gtest_discover_tests(sweep_service_test PROPERTIES LABELS service TIMEOUT 300)

# Needs the one-node Slurm cluster of scripts/slurm-local (SLURM_CONF).
add_executable(slurm_test slurm_test.cc)
target_include_directories(slurm_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(slurm_test PRIVATE rotortrim_proto nlohmann_json::nlohmann_json
  GTest::gtest_main)
target_compile_definitions(slurm_test PRIVATE TRIMCTL_PATH="$<TARGET_FILE:trimctl>"
  BIN_DIR="$<TARGET_FILE_DIR:trim-worker>" ROTORTRIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(slurm_test trimd trimctl trim-worker trim-eval)
gtest_discover_tests(slurm_test TEST_LIST slurm_tests PROPERTIES TIMEOUT 180)
rotortrim_label_discovered(slurm_tests service slurm)

# trimctl's command line (global options, unknown subcommands), real binaries.
add_executable(cli_test cli_test.cc)
target_include_directories(cli_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(cli_test PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(cli_test PRIVATE TRIMCTL_PATH="$<TARGET_FILE:trimctl>"
  TRIMD_PATH="$<TARGET_FILE:trimd>" ROTORTRIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test trimd trimctl)
gtest_discover_tests(cli_test PROPERTIES LABELS service TIMEOUT 120)

# `trimctl plot` with gnuplot, the images decoded with libpng and libxml2.
pkg_check_modules(PLOT_TEST_IMAGES IMPORTED_TARGET libpng libxml-2.0)
if(PLOT_TEST_IMAGES_FOUND)
  add_executable(plot_test plot_test.cc)
  target_include_directories(plot_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(plot_test PRIVATE rotortrim_proto PkgConfig::PLOT_TEST_IMAGES
    nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(plot_test PRIVATE TRIMCTL_PATH="$<TARGET_FILE:trimctl>"
    TRIMD_PATH="$<TARGET_FILE:trimd>")
  add_dependencies(plot_test trimd trimctl trim-worker)
  gtest_discover_tests(plot_test PROPERTIES LABELS service TIMEOUT 300)
  # `trimctl export vtk`, the files read back (the XML ones with libxml2).
  add_executable(export_test export_test.cc)
  target_include_directories(export_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(export_test PRIVATE rotortrim_proto PkgConfig::PLOT_TEST_IMAGES
    nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(export_test PRIVATE TRIMCTL_PATH="$<TARGET_FILE:trimctl>"
    TRIMD_PATH="$<TARGET_FILE:trimd>")
  add_dependencies(export_test trimd trimctl trim-worker)
  gtest_discover_tests(export_test PROPERTIES LABELS service TIMEOUT 300)
else()
  message(STATUS "plot_test and export_test not built: they need libpng-dev and libxml2-dev (pkg-config)")
endif()

# `trimctl watch` with elapsed times and estimates; --format json.
add_executable(watch_test watch_test.cc)
target_include_directories(watch_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(watch_test PRIVATE rotortrim_proto gRPC::grpc++
  nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(watch_test PRIVATE TRIMCTL_PATH="$<TARGET_FILE:trimctl>"
  TRIMD_PATH="$<TARGET_FILE:trimd>" WORKER_TEST_PATH="$<TARGET_FILE:trim-worker-test>")
add_dependencies(watch_test trimd trimctl trim-worker-test)
gtest_discover_tests(watch_test PROPERTIES LABELS service TIMEOUT 300)

# Roles on a shared trimd: job ownership, worker attribution, client certificates.
add_executable(access_test access_test.cc)
target_include_directories(access_test PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(access_test PRIVATE rotortrim_proto gRPC::grpc++ nlohmann_json::nlohmann_json
  GTest::gtest_main)
target_compile_definitions(access_test PRIVATE TRIMD_PATH="$<TARGET_FILE:trimd>"
  TRIMCTL_PATH="$<TARGET_FILE:trimctl>" WORKER_PATH="$<TARGET_FILE:trim-worker>")
add_dependencies(access_test trimd trimctl trim-worker)
gtest_discover_tests(access_test PROPERTIES LABELS service TIMEOUT 300)
