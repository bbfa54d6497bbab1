# Adapter: SQLite persistence of jobs and evaluations.
add_library(rotortrim_store STATIC evaluation_store.cc content_key.cc store_lock.cc)
target_include_directories(rotortrim_store PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rotortrim_store PUBLIC rotortrim_core rotortrim_proto SQLite::SQLite3 absl::statusor
  absl::strings PRIVATE rotortrim_convert nlohmann_json::nlohmann_json OpenSSL::Crypto)
