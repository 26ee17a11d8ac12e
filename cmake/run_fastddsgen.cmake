# Runs fastddsgen and fails the build when it prints an error: fastddsgen 2.3 sometimes exits 0
# after "ERROR". Called as: cmake -DFASTDDSGEN=... -DOUT=... -DINCLUDE=... -DIDL="a;b" -P this.
file(MAKE_DIRECTORY ${OUT})  # fastddsgen needs -d DIR to exist
execute_process(
  COMMAND ${FASTDDSGEN} -replace -I ${INCLUDE} -d ${OUT} ${IDL}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(TOLOWER "${out}${err}" text)
if(NOT rc EQUAL 0 OR text MATCHES "error")
  message(FATAL_ERROR "fastddsgen failed (exit ${rc}):\n${out}${err}")
endif()
