# Adapter: gRPC service, worker pool and job orchestration around the core.
add_library(rotortrim_rpc STATIC trim_service.cc access_check.cc credential_files.cc
  worker_session.cc job_manager.cc
  worker_pool.cc)
rotortrim_include_root(rotortrim_rpc server/rpc)
target_link_libraries(rotortrim_rpc PUBLIC rotortrim_proto rotortrim_access_token rotortrim_store rotortrim_convert
  rotortrim_core rotortrim_trim rotortrim_log rotortrim_metrics gRPC::grpc++ absl::str_format
  Threads::Threads PRIVATE OpenSSL::Crypto)
