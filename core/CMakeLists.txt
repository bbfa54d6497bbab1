# The case model shared by every process (trimctl, trimd, the workers): the
# catalogues of models and layer settings, the rules over them, invariant
# checks. Plain C++ on absl: no protobuf, gRPC, SQLite or MPI. Its only
# include root is core/include, so core cannot include the adapters' headers.
add_library(rotortrim_core STATIC src/model_catalogue.cc src/layer_settings.cc
  src/case_settings.cc src/setting_rules.cc src/scalar_text.cc
  src/check.cc src/trim_problem.cc src/rotor_geometry.cc src/case.cc
  src/case_spec.cc)
target_include_directories(rotortrim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(rotortrim_core PUBLIC absl::strings absl::str_format)
