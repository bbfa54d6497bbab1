# trimd's event log (spdlog): one line per event, text or JSON.
add_library(rotortrim_log STATIC event_log.cc)
rotortrim_include_root(rotortrim_log server/log)
target_link_libraries(rotortrim_log PUBLIC absl::status absl::statusor absl::strings
  PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json)
