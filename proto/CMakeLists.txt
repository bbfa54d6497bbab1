# Generated protobuf + gRPC code for the wire contract: its own library.
set(PROTO_SRC ${CMAKE_CURRENT_SOURCE_DIR}/rotortrim/v1/trim.proto)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN_DIR})
get_target_property(GRPC_CPP_PLUGIN gRPC::grpc_cpp_plugin LOCATION)
set(GEN_FILES
  ${GEN_DIR}/rotortrim/v1/trim.pb.cc ${GEN_DIR}/rotortrim/v1/trim.pb.h
  ${GEN_DIR}/rotortrim/v1/trim.grpc.pb.cc ${GEN_DIR}/rotortrim/v1/trim.grpc.pb.h)
add_custom_command(
  OUTPUT ${GEN_FILES}
  COMMAND protobuf::protoc
    --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
    --cpp_out=${GEN_DIR} --grpc_out=${GEN_DIR}
    --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
    ${PROTO_SRC}
  DEPENDS ${PROTO_SRC}
  COMMENT "Generating C++ from trim.proto")
add_library(rotortrim_proto STATIC ${GEN_FILES})
target_include_directories(rotortrim_proto PUBLIC ${GEN_DIR})
target_link_libraries(rotortrim_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_compile_options(rotortrim_proto PRIVATE -w)

# The build id (proto/build_info.h), regenerated at every build so that it
# follows commits made since cmake last ran.
set(BUILD_INFO_CC ${CMAKE_CURRENT_BINARY_DIR}/build_info.cc)
add_custom_target(rotortrim_build_id
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${BUILD_INFO_CC}
    -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/scripts/build_id.cmake
  BYPRODUCTS ${BUILD_INFO_CC}
  COMMENT "Build id"
  VERBATIM)
add_library(rotortrim_build_info STATIC ${BUILD_INFO_CC})
add_dependencies(rotortrim_build_info rotortrim_build_id)
rotortrim_include_root(rotortrim_build_info proto HEADERS build_info.h)

# The access token (proto/access_token.h): read by trimd, trimctl and workers.
add_library(rotortrim_access_token STATIC access_token.cc)
rotortrim_include_root(rotortrim_access_token proto HEADERS access_token.h)
target_link_libraries(rotortrim_access_token PUBLIC absl::statusor absl::strings absl::str_format)

# TLS credentials of trimd and of the channels to it (proto/tls.h).
# Also the client side's flags for both (proto/channel_security.h).
add_library(rotortrim_tls STATIC tls.cc channel_security.cc)
rotortrim_include_root(rotortrim_tls proto HEADERS tls.h channel_security.h)
target_link_libraries(rotortrim_tls PUBLIC rotortrim_access_token gRPC::grpc++ absl::statusor
  CLI11::CLI11)

add_subdirectory(convert)
