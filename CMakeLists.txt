cmake_minimum_required(VERSION 3.18...4.5)

# the version lives in one place, pyproject.toml; the C++ library and the Python
# package both take it from there
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(_millipede_version "${SKBUILD_PROJECT_VERSION}")
else()
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _version_line
       REGEX "^version = \"[0-9]+\\.[0-9]+\\.[0-9]+\"")
  string(REGEX REPLACE "^version = \"([0-9.]+)\"" "\\1" _millipede_version "${_version_line}")
endif()

project(millipede VERSION ${_millipede_version} LANGUAGES CXX)

set(_top_level OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(_top_level ON)
endif()

option(MILLIPEDE_TESTS "Build the Catch2 tests (run with ctest)" ${_top_level})
option(MILLIPEDE_BENCHMARKS "Build the benchmarks" ${_top_level})
option(MILLIPEDE_PYTHON "Build the Python module millipede._core" OFF)
option(MILLIPEDE_EXAMPLES "Build the C++ examples" ${_top_level})
option(MILLIPEDE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Bullet (optional): the "bullet" mechanics backend, built when pkg-config finds
# bullet-float64 (Debian: libbullet-dev), unless MILLIPEDE_WITH_BULLET=OFF
find_package(PkgConfig QUIET)
set(_bullet_found OFF)
if(PkgConfig_FOUND)
  pkg_check_modules(MILLIPEDE_BULLET QUIET IMPORTED_TARGET GLOBAL bullet-float64)
  if(MILLIPEDE_BULLET_FOUND)
    set(_bullet_found ON)
  endif()
endif()
option(MILLIPEDE_WITH_BULLET "Build the Bullet mechanics backend (needs pkg-config bullet-float64)"
       ${_bullet_found})
if(MILLIPEDE_WITH_BULLET AND NOT _bullet_found)
  message(FATAL_ERROR "MILLIPEDE_WITH_BULLET=ON but pkg-config finds no bullet-float64 "
                      "(Debian: apt-get install libbullet-dev pkg-config)")
endif()
message(STATUS "millipede: Bullet backend ${MILLIPEDE_WITH_BULLET}")

add_subdirectory(cpp)

if(MILLIPEDE_PYTHON)
  add_subdirectory(bindings/python)
endif()

if(MILLIPEDE_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(MILLIPEDE_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(MILLIPEDE_EXAMPLES)
  add_subdirectory(examples/cpp)
endif()

# --- install: headers, library and a relocatable package config -------------
# In a wheel (scikit-build-core sets SKBUILD) the C++ package goes inside the Python
# package, millipede/{include,lib}, where millipede.cmake_dir() finds its config.
include(CMakePackageConfigHelpers)
if(DEFINED SKBUILD)
  set(_inc "millipede/${CMAKE_INSTALL_INCLUDEDIR}")
  set(_lib "millipede/${CMAKE_INSTALL_LIBDIR}")
else()
  set(_inc "${CMAKE_INSTALL_INCLUDEDIR}")
  set(_lib "${CMAKE_INSTALL_LIBDIR}")
endif()
install(TARGETS millipede EXPORT millipedeTargets
        ARCHIVE DESTINATION ${_lib} COMPONENT dev
        LIBRARY DESTINATION ${_lib} COMPONENT dev
        INCLUDES DESTINATION ${_inc})  # the installed target's include directory
# the headers, without the template of version.hpp: the generated one goes in its place
install(DIRECTORY cpp/include/millipede DESTINATION ${_inc} COMPONENT dev PATTERN "*.in" EXCLUDE)
install(FILES ${PROJECT_BINARY_DIR}/generated/millipede/version.hpp
        DESTINATION ${_inc}/millipede COMPONENT dev)
install(EXPORT millipedeTargets NAMESPACE millipede::
        DESTINATION ${_lib}/cmake/millipede COMPONENT dev)
configure_package_config_file(cmake/millipedeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/millipedeConfig.cmake
  INSTALL_DESTINATION ${_lib}/cmake/millipede)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/millipedeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/millipedeConfig.cmake
              ${PROJECT_BINARY_DIR}/millipedeConfigVersion.cmake
        DESTINATION ${_lib}/cmake/millipede COMPONENT dev)
