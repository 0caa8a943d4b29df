# The C++ examples. Built inside the main build, or on their own as an outside project
# against an installed millipede (find_package), which the test find_package_consumer does.
cmake_minimum_required(VERSION 3.18...4.5)
project(millipede_examples LANGUAGES CXX)
if(NOT TARGET millipede::millipede)
  find_package(millipede CONFIG REQUIRED)
endif()
add_executable(drop_on_ground drop_on_ground.cpp)
target_link_libraries(drop_on_ground PRIVATE millipede::millipede)
add_executable(walk walk.cpp)
target_link_libraries(walk PRIVATE millipede::millipede)
