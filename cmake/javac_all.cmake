# SPDX-License-Identifier: MIT
# Compiles every .java under SRC into OUT with CLASSPATH (the lcm-spy type jar of gyrogonio_lcm.cmake).
# Inputs (-D): JAVAC, CLASSPATH, SRC, OUT.
file(GLOB_RECURSE _sources ${SRC}/*.java)
execute_process(COMMAND ${JAVAC} -nowarn -cp ${CLASSPATH} -d ${OUT} ${_sources} RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "javac failed (${_rc}) on the lcm-gen Java types")
endif()
