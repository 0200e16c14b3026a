# ctest python.install: `cmake --install` (the library and the python/ folder) into a fresh
# prefix, then import the installed package from there alone and bake + sample with it.
# -DBUILD_DIR= -DWORK_DIR= -DPYTHON= -DINSTALL_DIR= -DSOURCE_DIR=
file(REMOVE_RECURSE "${WORK_DIR}")
foreach(_sub libsdfcloth python)
  execute_process(COMMAND ${CMAKE_COMMAND} --install "${BUILD_DIR}/${_sub}" --prefix "${WORK_DIR}"
                  RESULT_VARIABLE _rc OUTPUT_QUIET)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "cmake --install ${BUILD_DIR}/${_sub} failed (${_rc})")
  endif()
endforeach()
set(_code "import sdfcloth, numpy as np; assert sdfcloth.__file__.startswith('${WORK_DIR}'), sdfcloth.__file__; g = sdfcloth.bake('${SOURCE_DIR}/data/meshes/box.obj', resolution=16); phi, grad = g.sample(np.zeros((1, 3))); assert phi[0] < 0; print('installed sdfcloth', sdfcloth.__version__, 'at', sdfcloth.__file__)")
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONPATH "PYTHONPATH=${WORK_DIR}/${INSTALL_DIR}"
                        "${PYTHON}" -c "${_code}"
                WORKING_DIRECTORY "${WORK_DIR}" RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "the installed package does not import from ${WORK_DIR}/${INSTALL_DIR}")
endif()
