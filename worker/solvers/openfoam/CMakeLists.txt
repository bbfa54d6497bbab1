# trim-openfoam: OpenFOAM's rotorDisk behind the external-solver protocol
# (docs/openfoam.md). OpenFOAM is needed only at run time.
add_library(rotortrim_openfoam STATIC settings.cc rotor_setup.cc mesh.cc foam_dict.cc
  case_writer.cc foam_log.cc foam_field.cc foam_runner.cc loads.cc warm_start.cc)
rotortrim_include_root(rotortrim_openfoam worker/solvers/openfoam)
target_link_libraries(rotortrim_openfoam PUBLIC rotortrim_aero rotortrim_convert
  rotortrim_proto absl::status absl::statusor absl::strings absl::str_format)

add_executable(trim-openfoam main.cc)
target_link_libraries(trim-openfoam PRIVATE rotortrim_openfoam rotortrim_external_protocol
  rotortrim_build_info CLI11::CLI11)
install(TARGETS trim-openfoam)
