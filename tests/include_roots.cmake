# Each library's include root (scripts/include_root.cmake) holds only its own
# headers and those of what it links, so an include the wrong way does not
# compile. For a source of each library, a probe that includes a header the
# library must not see is compiled with that source's command
# (compile_commands.json, preprocessing only) and must fail; a probe that includes a header of a
# dependency must compile.
#   cmake -DCOMMANDS=compile_commands.json -DSOURCE_DIR=repo -DWORK=dir -P include_roots.cmake

# source of the library | headers it may include | headers it must not
cmake_policy(SET CMP0054 NEW)
set(probes
  "core/src/trim_problem.cc|core/layer_settings.h|server/trim/trim_spec.h,proto/convert/case_convert.h"
  "server/trim/newton.cc|core/trim_problem.h|worker/aero/actuator_model.h,proto/convert/case_convert.h,server/store/evaluation_store.h"
  "worker/aero/actuator_model.cc|core/case_settings.h|server/trim/trim_spec.h,proto/convert/case_convert.h"
  "proto/convert/case_convert.cc|server/trim/trim_spec.h,worker/aero/rotor_case.h|server/store/evaluation_store.h,client/case_file.h,worker/evaluate.h"
  "server/store/evaluation_store.cc|core/model_catalogue.h,proto/convert/wire.h|worker/aero/actuator_model.h,server/trim/trim_spec.h,proto/convert/case_convert.h,server/rpc/job_manager.h"
  "client/case_file.cc|proto/convert/wire.h,core/trim_problem.h|client/commands.h,server/store/evaluation_store.h,proto/convert/case_convert.h,worker/aero/rotor_case.h,server/trim/trim_spec.h"
  "worker/evaluate.cc|worker/models/model.h|client/case_file.h,server/rpc/job_manager.h,worker/coordinator_session.h"
  "worker/models/actuator.cc|worker/aero/actuator_model.h|worker/testing/analytic_model.h,worker/evaluate.h")

file(READ ${COMMANDS} json)
string(JSON count LENGTH "${json}")
math(EXPR last "${count} - 1")
file(MAKE_DIRECTORY ${WORK})
set(failures "")
set(checked 0)
foreach(probe ${probes})
  string(REPLACE "|" ";" parts "${probe}")
  list(GET parts 0 source)
  list(GET parts 1 allowed)
  list(GET parts 2 refused)
  string(REPLACE "," ";" allowed "${allowed}")
  string(REPLACE "," ";" refused "${refused}")
  # The source's compile command.
  set(command "")
  foreach(i RANGE ${last})
    string(JSON file GET "${json}" ${i} file)
    if(file STREQUAL "${SOURCE_DIR}/${source}")
      # The library's own command (trimd-tsan compiles some of the same
      # sources with the whole tree's root).
      string(JSON command GET "${json}" ${i} command)
      string(JSON directory GET "${json}" ${i} directory)
      if(command MATCHES "CMakeFiles/rotortrim_")
        break()
      endif()
      set(command "")
    endif()
  endforeach()
  if(command STREQUAL "")
    message(FATAL_ERROR "${source}: not in ${COMMANDS}")
  endif()
  separate_arguments(args UNIX_COMMAND "${command}")
  # Drop "-o OUT" and "-c SOURCE"; the probe is only preprocessed.
  set(flags "")
  set(skip FALSE)
  foreach(a ${args})
    if(skip)
      set(skip FALSE)
    elseif(a STREQUAL "-o" OR a STREQUAL "-c")
      set(skip TRUE)
    else()
      list(APPEND flags "${a}")
    endif()
  endforeach()
  foreach(kind IN ITEMS allowed refused)
    foreach(header ${${kind}})
      string(MAKE_C_IDENTIFIER "${source}_${header}" name)
      set(probe_file ${WORK}/${name}.cc)
      file(WRITE ${probe_file} "#include \"${header}\"\n")
      execute_process(COMMAND ${flags} -E -o /dev/null ${probe_file}
        WORKING_DIRECTORY ${directory} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
      math(EXPR checked "${checked} + 1")
      if(kind STREQUAL "allowed" AND NOT rc EQUAL 0)
        string(APPEND failures "${source} cannot include its dependency's ${header}:\n${err}\n")
      elseif(kind STREQUAL "refused" AND rc EQUAL 0)
        string(APPEND failures "${source} can include ${header}, a library it must not see\n")
      elseif(kind STREQUAL "refused" AND NOT err MATCHES "No such file")
        string(APPEND failures "${source} + ${header} failed for another reason:\n${err}\n")
      endif()
    endforeach()
  endforeach()
endforeach()
if(NOT failures STREQUAL "")
  message(FATAL_ERROR "${failures}")
endif()
message(STATUS "${checked} probes: every library sees its dependencies and none of the rest")
