# Pure aerodynamic models: no gRPC, protobuf, SQLite or MPI (std, Eigen, absl).

# Builtin airfoil tables: the shipped C81 files become string constants.
set(ROTORTRIM_NACA0012_C81_FILE ${PROJECT_SOURCE_DIR}/cases/airfoils/naca0012.c81)
file(READ ${ROTORTRIM_NACA0012_C81_FILE} ROTORTRIM_NACA0012_C81)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ROTORTRIM_NACA0012_C81_FILE})
configure_file(builtin_airfoils.cc.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_airfoils.cc @ONLY)

add_library(rotortrim_aero STATIC
  airfoil.cc
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_airfoils.cc
  inflow.cc
  flapping.cc
  interference.cc
  actuator_model.cc)
# Headers are included as "worker/aero/..." (scripts/include_root.cmake).
rotortrim_include_root(rotortrim_aero worker/aero)
target_link_libraries(rotortrim_aero PUBLIC rotortrim_core absl::status absl::statusor absl::strings
  Eigen3::Eigen)
# The models are the hot code: -O3 in optimized builds (RelWithDebInfo is -O2
# otherwise). No fast-math: results stay IEEE, bitwise those of -O2.
target_compile_options(rotortrim_aero PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
# Unsteady free-wake lifting-line model (layer 2, docs/unsteady_model.md). The
# Biot-Savart kernel is built at -O3 without errno-setting math so that its
# loops vectorize (it dispatches on the CPU's vector ISA at run time).
target_sources(rotortrim_aero PRIVATE unsteady_model.cc vortex_kernel.cc)
set_source_files_properties(vortex_kernel.cc PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno")
