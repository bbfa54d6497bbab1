# Adapter: wire contract <-> domain types, with request validation.
add_library(rotortrim_convert STATIC case_convert.cc layer_fields.cc case_fields.cc)
target_include_directories(rotortrim_convert PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rotortrim_convert PUBLIC rotortrim_core rotortrim_proto rotortrim_aero rotortrim_trim
  absl::strings)
