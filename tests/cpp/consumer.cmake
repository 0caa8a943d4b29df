# Installs the library into a scratch prefix, then builds and runs examples/cpp as an
# outside project that only knows find_package(millipede CONFIG REQUIRED).
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGV}")
  endif()
endfunction()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/lib -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release
    -DMILLIPEDE_TESTS=OFF -DMILLIPEDE_BENCHMARKS=OFF -DMILLIPEDE_EXAMPLES=OFF
    -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/lib)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/lib --component dev)
# the generated version.hpp is installed, never its template
file(GLOB_RECURSE _templates ${WORK_DIR}/prefix/*.in)
if(_templates OR NOT EXISTS ${WORK_DIR}/prefix/include/millipede/version.hpp)
  message(FATAL_ERROR "install: templates ${_templates}, or no generated version.hpp")
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/cpp -B ${WORK_DIR}/app -G ${GENERATOR}
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/app)
run(${WORK_DIR}/app/drop_on_ground)
run(${WORK_DIR}/app/walk)
