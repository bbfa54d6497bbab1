add_subdirectory(aero)

# The model interface, the registry that finds a model by name, and the
# built-in models, one file each (worker/models/model.h). Binaries register
# the models they offer explicitly in main.
add_library(rotortrim_models STATIC models/model.cc models/builtin_models.cc models/actuator.cc
  models/unsteady.cc)
rotortrim_include_root(rotortrim_models worker/models)
target_link_libraries(rotortrim_models PUBLIC rotortrim_convert rotortrim_aero rotortrim_core
  rotortrim_proto absl::status absl::statusor absl::strings)

# Assignment -> model call -> result (protobuf and the pure models only; no
# MPI, no gRPC, so that trim-eval starts fast).
add_library(rotortrim_evaluate STATIC evaluate.cc)
rotortrim_include_root(rotortrim_evaluate worker HEADERS evaluate.h)
target_link_libraries(rotortrim_evaluate PUBLIC rotortrim_models rotortrim_convert rotortrim_aero
  rotortrim_proto)

# Adapter: MPI + gRPC around the pure aero models, and the external-solver runner.
add_library(rotortrim_worker STATIC external_solver.cc coordinator_session.cc mpi_channel.cc
  allocation_end.cc)
rotortrim_include_root(rotortrim_worker worker HEADERS allocation_end.h coordinator_session.h
  external_solver.h mpi_channel.h)
target_link_libraries(rotortrim_worker PUBLIC rotortrim_evaluate rotortrim_convert rotortrim_aero
  rotortrim_access_token rotortrim_tls
  rotortrim_proto gRPC::grpc++ MPI::MPI_CXX Threads::Threads)

# trim-worker's program, run by trim-worker and trim-worker-test with the
# models each offers.
add_library(rotortrim_worker_main STATIC worker_main.cc)
rotortrim_include_root(rotortrim_worker_main worker HEADERS worker_main.h)
target_link_libraries(rotortrim_worker_main PUBLIC rotortrim_worker rotortrim_build_info
  CLI11::CLI11)

add_executable(trim-worker main.cc)
target_link_libraries(trim-worker PRIVATE rotortrim_worker_main)
install(TARGETS trim-worker)

# request.json / result.json of the external-solver protocol, as a solver sees them.
add_library(rotortrim_external_protocol STATIC external_protocol.cc)
rotortrim_include_root(rotortrim_external_protocol worker HEADERS external_protocol.h)
target_link_libraries(rotortrim_external_protocol PUBLIC rotortrim_proto absl::status absl::statusor)

# A built-in model behind the external-solver protocol (docs/external_solvers.md):
# trim-eval's program, run by trim-eval and trim-eval-test.
add_library(rotortrim_trim_eval STATIC trim_eval.cc)
rotortrim_include_root(rotortrim_trim_eval worker HEADERS trim_eval.h)
target_link_libraries(rotortrim_trim_eval PUBLIC rotortrim_evaluate rotortrim_external_protocol
  rotortrim_convert rotortrim_build_info CLI11::CLI11)
add_executable(trim-eval trim_eval_main.cc)
target_link_libraries(trim-eval PRIVATE rotortrim_trim_eval)
install(TARGETS trim-eval)

# The analytic test model and the test workers that offer it (trim-worker-test,
# trim-eval-test): for the tests and benchmarks only, not installed.
if(ROTORTRIM_TESTS OR ROTORTRIM_BENCH)
  add_subdirectory(testing)
endif()

# External solvers shipped with rotortrim.
add_subdirectory(solvers/openfoam)
