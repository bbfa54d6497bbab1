# The wire contract's helpers that need no domain type (status names, loads,
# layer and case settings on the wire, a whole case as given): the store, the
# case-file parser and trimctl use them without seeing the models or the
# trim engine.
add_library(rotortrim_wire STATIC wire.cc layer_fields.cc case_fields.cc case_given.cc)
rotortrim_include_root(rotortrim_wire proto/convert HEADERS wire.h layer_fields.h case_fields.h
  case_given.h)
target_link_libraries(rotortrim_wire PUBLIC rotortrim_core rotortrim_proto absl::status
  absl::statusor absl::strings)

# Wire contract <-> domain types of the models and the engine, with request
# validation.
add_library(rotortrim_convert STATIC case_convert.cc)
rotortrim_include_root(rotortrim_convert proto/convert HEADERS case_convert.h)
target_link_libraries(rotortrim_convert PUBLIC rotortrim_wire rotortrim_aero rotortrim_trim
  absl::strings)
