add_subdirectory(log)
add_subdirectory(metrics)
add_subdirectory(store)
add_subdirectory(rpc)

add_executable(trimd main.cc local_workers.cc)
target_include_directories(trimd PRIVATE ${PROJECT_SOURCE_DIR})  # its own server/local_workers.h
target_link_libraries(trimd PRIVATE rotortrim_rpc rotortrim_log rotortrim_metrics_http PkgConfig::SYSTEMD rotortrim_build_info rotortrim_tls gRPC::grpc++_reflection
  CLI11::CLI11)
install(TARGETS trimd)

# trimd with its concurrent code (service, worker pool, job manager, store,
# log, metrics) compiled with ThreadSanitizer, for scripts/tsan (the service
# and fault tests run against it): trimd's sources and those of these
# libraries, their link libraries (the cores and protos, not instrumented).
# Built on request only (cmake --build build --target trimd-tsan).
# Everything that includes protobuf's headers is instrumented too: they lay
# out some classes differently under ThreadSanitizer.
set(tsan_libraries rotortrim_rpc rotortrim_store rotortrim_log rotortrim_metrics
  rotortrim_metrics_http rotortrim_proto rotortrim_wire rotortrim_convert rotortrim_access_token
  rotortrim_tls)
get_target_property(tsan_sources trimd SOURCES)
get_target_property(tsan_links trimd LINK_LIBRARIES)
foreach(lib ${tsan_libraries})
  get_target_property(dir ${lib} SOURCE_DIR)
  get_target_property(sources ${lib} SOURCES)
  foreach(source ${sources})
    if(IS_ABSOLUTE ${source})
      list(APPEND tsan_sources ${source})
    else()
      list(APPEND tsan_sources ${dir}/${source})
    endif()
  endforeach()
  get_target_property(links ${lib} LINK_LIBRARIES)
  list(APPEND tsan_links ${links})
  get_target_property(includes ${lib} INCLUDE_DIRECTORIES)
  if(includes)
    list(APPEND tsan_includes ${includes})
  endif()
endforeach()
list(REMOVE_ITEM tsan_links ${tsan_libraries})
list(REMOVE_DUPLICATES tsan_links)
add_executable(trimd-tsan EXCLUDE_FROM_ALL ${tsan_sources})
target_compile_options(trimd-tsan PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
target_link_options(trimd-tsan PRIVATE -fsanitize=thread)
target_include_directories(trimd-tsan PRIVATE ${PROJECT_SOURCE_DIR} ${tsan_includes})
target_link_libraries(trimd-tsan PRIVATE ${tsan_links})
add_dependencies(trimd-tsan rotortrim_proto)  # its generated sources
