# trimctl: CLI adapter. The case-file parser is its own library (tests use it).
include(case_file.cmake)

add_library(rotortrim_client STATIC commands.cc format.cc local_server.cc trimd_client.cc
  sweep.cc sweep_plan.cc sweep_report.cc sweep_state.cc store_backup.cc
  plot.cc plot_figure.cc plot_command.cc gnuplot.cc
  evaluation_record.cc plot_azimuth.cc disk_grid.cc plot_disk.cc vtk_export.cc export_command.cc
  plot_series.cc watch_progress.cc sweep_progress.cc wake_lines.cc query_filters.cc)
rotortrim_include_root(rotortrim_client client EXCLUDE case_file.h yaml_tree.h)
target_link_libraries(rotortrim_client PUBLIC rotortrim_casefile rotortrim_convert rotortrim_proto
  rotortrim_access_token rotortrim_tls
  gRPC::grpc++ nlohmann_json::nlohmann_json absl::str_format SQLite::SQLite3)

add_executable(trimctl main.cc)
target_link_libraries(trimctl PRIVATE rotortrim_client rotortrim_build_info CLI11::CLI11)
install(TARGETS trimctl)
