# Adapter: SQLite persistence of jobs and evaluations.
add_library(rotortrim_store STATIC evaluation_store.cc content_key.cc store_lock.cc)
rotortrim_include_root(rotortrim_store server/store)
target_link_libraries(rotortrim_store PUBLIC rotortrim_core rotortrim_proto SQLite::SQLite3 absl::statusor
  absl::strings PRIVATE rotortrim_wire nlohmann_json::nlohmann_json OpenSSL::Crypto)
