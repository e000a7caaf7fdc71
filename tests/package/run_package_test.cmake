# ctest package_consumer: cmake -P this with BUILD_DIR, WORK_DIR, SOURCE_DIR, SCENE, CXX,
# CXX_FLAGS, LINKER_FLAGS, EXPECT (a regex of the consumer's output), and PYTHON where the Python module is built (it must import from
# the prefix). Installs the built tree into a fresh prefix, then configures,
# builds and runs the consumer project in this directory against it (nothing of liquefy is
# recompiled: the consumer only links the installed static libraries).
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  string(STRIP "${out}" out)
  set(out "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
file(GLOB_RECURSE config ${prefix}/*/liquefyConfig.cmake ${prefix}/*/liquefyConfigVersion.cmake)
list(LENGTH config n)
if(NOT n EQUAL 2 OR NOT EXISTS ${prefix}/include/liquefy/core/error.hpp OR NOT EXISTS ${prefix}/bin/liquefy)
  message(FATAL_ERROR "the install into ${prefix} lacks the package files, the headers or bin/liquefy")
endif()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_CXX_COMPILER=${CXX} "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}"
    -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run(${WORK_DIR}/build/consumer ${SCENE})
message("${out}")
if(NOT out MATCHES "${EXPECT}")
  message(FATAL_ERROR "the consumer printed\n${out}\nnot\n${EXPECT}")
endif()
if(PYTHON)
  file(GLOB_RECURSE module ${prefix}/liquefy*.so)
  list(FILTER module INCLUDE REGEX "/dist-packages/")
  if(NOT module)
    message(FATAL_ERROR "the Python module was not installed under ${prefix}")
  endif()
  get_filename_component(module_dir "${module}" DIRECTORY)
  # (no ';' in the code: run() passes its arguments on as a list)
  run(${CMAKE_COMMAND} -E env PYTHONPATH=${module_dir} ${PYTHON} -c
      "import liquefy, sys\nassert liquefy.__file__.startswith(sys.argv[1]), liquefy.__file__\nprint('python module', liquefy.__version__)"
      ${prefix})
  message("${out}")
endif()
