# Fails if BINARY defines any function of the aerodynamic models
# (rotortrim::aero, strong text symbols): trimd and trimctl take the model
# names, revisions and settings from core/ and never link the numerics.
# Weak symbols are the inline members of the case's data types.
execute_process(COMMAND ${NM} -C --defined-only ${BINARY}
  OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} ${BINARY} failed (${rc})")
endif()
string(REGEX MATCHALL "[^\n]* [Tt] rotortrim::aero::[^\n]*" found "${symbols}")
list(LENGTH found count)
if(count GREATER 0)
  list(SUBLIST found 0 10 first)
  string(REPLACE ";" "\n" first "${first}")
  message(FATAL_ERROR "${BINARY} defines ${count} model functions, e.g.:\n${first}")
endif()
message(STATUS "${BINARY}: no model functions")
