# Pure Newton trim engine: Eigen and absl::Status only.
add_library(rotortrim_trim STATIC newton.cc trim_runner.cc)
rotortrim_include_root(rotortrim_trim server/trim)
target_link_libraries(rotortrim_trim PUBLIC rotortrim_core absl::status absl::statusor absl::strings Eigen3::Eigen)
