configure_file(include/millipede/version.hpp.in
               ${PROJECT_BINARY_DIR}/generated/millipede/version.hpp @ONLY)

add_library(millipede
  src/batch.cpp
  src/params.cpp
  src/rng.cpp
  src/block_tridiagonal.cpp
  src/body.cpp
  src/brain.cpp
  src/contacts.cpp
  src/integrators.cpp
  src/legs.cpp
  src/mechanics_native.cpp
  src/body_grid.cpp
  src/near.cpp
  src/obstacles.cpp
  src/pose.cpp
  src/shapes.cpp
  src/world.cpp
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
# names libraries it does not ship, so it is not used. Only bullet_backend.cpp includes
# Bullet, and the library links it privately.
if(MILLIPEDE_WITH_BULLET)
  target_sources(millipede PRIVATE src/bullet_backend.cpp src/mechanics_bullet.cpp)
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
