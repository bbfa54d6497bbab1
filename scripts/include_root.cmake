# rotortrim_include_root(TARGET DIR [HEADERS pattern...] [EXCLUDE name...])
#
# Gives library TARGET an include root of its own,
# ${CMAKE_BINARY_DIR}/include/TARGET, holding links to its headers under
# their paths in the source tree (DIR/x.h is included as "DIR/x.h"). A
# source then sees its own headers and those of the libraries it links
# (their roots are PUBLIC), and an include of any other library's header
# fails to compile: a dependency the wrong way does not build.
#
# HEADERS: globs relative to DIR (default "*.h"); EXCLUDE: names among them
# that belong to another library of the same directory.
function(rotortrim_include_root target dir)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "HEADERS;EXCLUDE")
  if(NOT arg_HEADERS)
    set(arg_HEADERS "*.h")
  endif()
  set(root ${CMAKE_BINARY_DIR}/include/${target})
  file(REMOVE_RECURSE ${root}/${dir})
  file(MAKE_DIRECTORY ${root}/${dir})
  set(count 0)
  foreach(pattern ${arg_HEADERS})
    file(GLOB headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/${pattern})
    foreach(header ${headers})
      get_filename_component(name ${header} NAME)
      if(NOT name IN_LIST arg_EXCLUDE)
        file(CREATE_LINK ${header} ${root}/${dir}/${name} SYMBOLIC)
        math(EXPR count "${count} + 1")
      endif()
    endforeach()
  endforeach()
  if(count EQUAL 0)
    message(FATAL_ERROR "rotortrim_include_root(${target} ${dir}): no headers")
  endif()
  target_include_directories(${target} PUBLIC ${root})
endfunction()
