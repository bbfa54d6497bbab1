cmake_minimum_required(VERSION 3.20)
project(rotortrim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Debug information of RelWithDebInfo builds: full (-g, the default) or
# lines (-g1: line tables only; the same code, backtraces and sanitizer
# reports keep file:line, about a fifth less compile time). Taken from the
# environment variable of the same name at a build directory's first
# configure; .ci/run sets it to lines.
set(ROTORTRIM_DEBUG_INFO "$ENV{ROTORTRIM_DEBUG_INFO}"
    CACHE STRING "Debug information of RelWithDebInfo builds: full or lines")
if(ROTORTRIM_DEBUG_INFO STREQUAL "lines")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG")
elseif(NOT ROTORTRIM_DEBUG_INFO STREQUAL "" AND NOT ROTORTRIM_DEBUG_INFO STREQUAL "full")
  message(FATAL_ERROR "ROTORTRIM_DEBUG_INFO must be full or lines (got '${ROTORTRIM_DEBUG_INFO}')")
endif()

option(ROTORTRIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROTORTRIM_TESTS "Build the tests" ON)
option(ROTORTRIM_BENCH "Build the benchmarks" ON)
# Off by default: binaries built with it may not run on an older CPU (a
# cluster's compute nodes may differ from the build host). docs/performance.md
# gives the model timings with and without it.
option(ROTORTRIM_NATIVE "Tune for the build machine's CPU (-march=native: AVX2/AVX-512, FMA)" OFF)

add_compile_options(-Wall -Wextra)
if(ROTORTRIM_NATIVE)
  add_compile_options(-march=native)
endif()
if(ROTORTRIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# ThreadSanitizer (scripts/tsan: trimd, whose concurrent service tests then
# run against it).
option(ROTORTRIM_TSAN "Build with ThreadSanitizer" OFF)
if(ROTORTRIM_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
# libFuzzer targets (tests/fuzz; clang only): everything instrumented for
# coverage and ASan/UBSan, the fuzzers linked with libFuzzer's main.
option(ROTORTRIM_FUZZ "Build the libFuzzer targets (CXX=clang++)" OFF)
if(ROTORTRIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROTORTRIM_FUZZ needs clang++ (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(absl CONFIG REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
# The case-file parser's YAML reader.
pkg_check_modules(LIBYAML REQUIRED IMPORTED_TARGET yaml-0.1)
# sd_notify: trimd tells systemd (Type=notify) when it listens.
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
# trimd's Prometheus endpoint (--metrics-listen).
pkg_check_modules(MICROHTTPD REQUIRED IMPORTED_TARGET libmicrohttpd)
find_package(Threads REQUIRED)

include(scripts/include_root.cmake)
add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(server/trim)
add_subdirectory(server)
add_subdirectory(worker)
add_subdirectory(client)

if(ROTORTRIM_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
elseif(ROTORTRIM_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(ROTORTRIM_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
