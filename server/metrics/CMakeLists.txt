# trimd's Prometheus metrics: the registry (plain C++) and its HTTP endpoint.
add_library(rotortrim_metrics STATIC metrics.cc)
rotortrim_include_root(rotortrim_metrics server/metrics EXCLUDE metrics_http.h)
target_link_libraries(rotortrim_metrics PUBLIC absl::strings absl::str_format)

add_library(rotortrim_metrics_http STATIC metrics_http.cc)
rotortrim_include_root(rotortrim_metrics_http server/metrics HEADERS metrics_http.h)
target_link_libraries(rotortrim_metrics_http PUBLIC rotortrim_metrics absl::statusor
  PRIVATE PkgConfig::MICROHTTPD)
