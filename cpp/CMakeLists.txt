configure_file(include/millipede/version.hpp.in
               ${PROJECT_BINARY_DIR}/generated/millipede/version.hpp @ONLY)

add_library(millipede
  # the public API (world.cpp, params.cpp, batch.cpp) over the layers (design.md, "Layers")
  src/batch.cpp
  src/params.cpp
  src/world.cpp
  src/millipede.cpp
  src/recorder.cpp
  src/step/checkpoint.cpp
  src/step/stepper.cpp
  src/state/blob.cpp
  src/util/rng.cpp
  src/geometry/body_grid.cpp
  src/geometry/ground.cpp
  src/geometry/legs.cpp
  src/geometry/obstacles.cpp
  src/geometry/pose.cpp
  src/geometry/shapes.cpp
  src/state/body.cpp
  src/state/legs.cpp
  src/rules/brain.cpp
  src/rules/control.cpp
  src/rules/legs.cpp
  src/rules/leg_rules.cpp
  src/rules/near.cpp
  src/mechanics/native/block_tridiagonal.cpp
  src/mechanics/native/contacts.cpp
  src/mechanics/native/integrators.cpp
  src/mechanics/native/leg_loads.cpp
  src/mechanics/native/native.cpp
  src/mechanics/native/obstacle_contacts.cpp
)
add_library(millipede::millipede ALIAS millipede)
target_include_directories(millipede
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/src)
find_package(fcl 0.7 REQUIRED)
target_link_libraries(millipede PUBLIC Eigen3::Eigen PRIVATE fcl)

# Bullet, the second mechanics backend (WorldParams.backend = "bullet"), in double
# precision: pkg-config's bullet-float64 (its cflags carry -DBT_USE_DOUBLE_PRECISION, so
# every file that includes a Bullet header agrees on btScalar). Debian's BulletConfig.cmake
# names libraries it does not ship, so it is not used. Only mechanics/bullet/ includes
# Bullet, and the library links it privately.
if(MILLIPEDE_WITH_BULLET)
  target_sources(millipede PRIVATE src/mechanics/bullet/bullet_world.cpp src/mechanics/bullet/bullet.cpp)
  target_link_libraries(millipede PRIVATE PkgConfig::MILLIPEDE_BULLET)
  target_compile_definitions(millipede PUBLIC MILLIPEDE_HAS_BULLET=1)
endif()
target_compile_features(millipede PUBLIC cxx_std_17)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(millipede PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(MILLIPEDE_WARNINGS_AS_ERRORS)
    target_compile_options(millipede PRIVATE -Werror)
  endif()
endif()

# the private headers, for the tests and benchmarks that check internals
add_library(millipede_internal INTERFACE)
target_include_directories(millipede_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(millipede_internal INTERFACE millipede)
