find_package(Catch2 2 REQUIRED)
include(Catch)

add_executable(millipede_tests
  main.cpp
  alloc_count.cpp
  test_block_tridiagonal.cpp
  test_physics.cpp
  test_stability.cpp
  test_determinism.cpp
  test_validation.cpp
  test_integrators.cpp
  test_legs.cpp
  test_fastmath.cpp
  test_obstacles.cpp
  test_mesh.cpp
  test_rules.cpp
  test_jacobians.cpp
  test_flat_field.cpp
  test_batch.cpp
  test_body_grid.cpp
  test_memory.cpp
)
if(MILLIPEDE_WITH_BULLET)
  target_sources(millipede_tests PRIVATE test_bullet.cpp test_bullet_spring2.cpp)
  target_link_libraries(millipede_tests PRIVATE PkgConfig::MILLIPEDE_BULLET)  # the Spring2 measurement
endif()
target_include_directories(millipede_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
find_package(fcl 0.7 REQUIRED)
target_link_libraries(millipede_tests PRIVATE millipede_internal Catch2::Catch2 fcl)
catch_discover_tests(millipede_tests)
# ctest's test names are the Catch2 names, and a ';' in one splits it (a CMake list) into
# names that match no test case, which ctest then reports as passed without running it
file(GLOB _test_sources ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_src IN LISTS _test_sources)
  file(STRINGS ${_src} _bad REGEX "(TEST_CASE|SCENARIO)\\(\"[^\"]*;")
  if(_bad)
    message(FATAL_ERROR "${_src}: a test name with ';' (ctest would not run it): ${_bad}")
  endif()
endforeach()

# an outside project finds the installed library with find_package(millipede)
add_test(NAME find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer.cmake)
