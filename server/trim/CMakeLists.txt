# Pure Newton trim engine: Eigen and absl::Status only.
add_library(rotortrim_trim STATIC newton.cc trim_runner.cc)
target_include_directories(rotortrim_trim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rotortrim_trim PUBLIC rotortrim_core absl::status absl::statusor absl::strings Eigen3::Eigen)
