# cmake -DNM=nm -DBINARY=path -DPATTERN=regex -DEXPECT=absent|present -P check_symbols.cmake
# Lists BINARY's symbols (nm -C) and fails unless lines matching PATTERN are
# absent (EXPECT=absent) or present (EXPECT=present). A binary without any
# symbols fails too: the check would say nothing.
foreach(var NM BINARY PATTERN EXPECT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_symbols.cmake needs -D${var}=...")
  endif()
endforeach()
execute_process(COMMAND ${NM} -C ${BINARY}
  OUTPUT_VARIABLE symbols ERROR_VARIABLE errors RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR symbols STREQUAL "")
  message(FATAL_ERROR "${NM} -C ${BINARY} failed (${rc}): ${errors}")
endif()
string(REGEX MATCHALL "[^\n]*(${PATTERN})[^\n]*" matches "${symbols}")
list(LENGTH matches count)
if(EXPECT STREQUAL "absent" AND count GREATER 0)
  list(SUBLIST matches 0 5 first)
  list(JOIN first "\n  " first)
  message(FATAL_ERROR "${BINARY} holds ${count} symbols matching "
          "\"${PATTERN}\", e.g.\n  ${first}")
elseif(EXPECT STREQUAL "present" AND count EQUAL 0)
  message(FATAL_ERROR "${BINARY} holds no symbol matching \"${PATTERN}\"")
endif()
message(STATUS "${BINARY}: ${count} symbols match \"${PATTERN}\" (${EXPECT})")
