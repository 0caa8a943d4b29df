# The Python module millipede._core. pybind11 comes from pip (a build requirement in
# pyproject.toml); Python must be found first, with the new FindPython, so that
# pybind11 does not fall back to its old finder (which mis-finds Python under CMake 4).
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT DEFINED pybind11_DIR)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
                  OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_core MODULE
  module.cpp
  expose_params.cpp
  expose_shapes.cpp
  expose_brain.cpp
  expose_millipede.cpp
  expose_recorder.cpp
  expose_profile.cpp
  expose_world.cpp
  expose_batch.cpp
  expose_geometry.cpp
  expose_rollout.cpp
)
target_link_libraries(_core PRIVATE millipede)
target_compile_definitions(_core PRIVATE MILLIPEDE_VERSION_INFO="${PROJECT_VERSION}")
install(TARGETS _core LIBRARY DESTINATION millipede COMPONENT python)
# the shipped scenarios, found by name by `millipede run NAME`
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/scenarios/ DESTINATION millipede/scenarios COMPONENT python
        FILES_MATCHING PATTERN "*.toml")
