# Case-file parser (YAML -> rotortrim.v1.TrimRequest), included from
# client/CMakeLists.txt. Format: docs/case_file.md.
add_library(rotortrim_casefile STATIC ${CMAKE_CURRENT_LIST_DIR}/case_file.cc
  ${CMAKE_CURRENT_LIST_DIR}/yaml_tree.cc)
rotortrim_include_root(rotortrim_casefile client HEADERS case_file.h yaml_tree.h)
target_link_libraries(rotortrim_casefile
  PUBLIC rotortrim_proto absl::status absl::statusor
  PRIVATE rotortrim_wire
  PRIVATE PkgConfig::LIBYAML absl::strings)
