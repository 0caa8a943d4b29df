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

# The README's C++ block, extracted at configure time, so that the program the README
# shows is one that compiles (and scripts/test_pip_install.sh runs it).
set(_readme "${CMAKE_CURRENT_SOURCE_DIR}/../../README.md")
if(EXISTS "${_readme}")
  file(READ "${_readme}" _readme_text)
  string(REGEX MATCH "```cpp\n([^`]*)```" _readme_block "${_readme_text}")
  if(NOT CMAKE_MATCH_1)
    message(FATAL_ERROR "${_readme}: no ```cpp block")
  endif()
  file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/readme_snippet.cpp.new" "${CMAKE_MATCH_1}")
  configure_file("${CMAKE_CURRENT_BINARY_DIR}/readme_snippet.cpp.new" "${CMAKE_CURRENT_BINARY_DIR}/readme_snippet.cpp"
                 COPYONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_readme}")
  add_executable(readme_snippet "${CMAKE_CURRENT_BINARY_DIR}/readme_snippet.cpp")
  target_link_libraries(readme_snippet PRIVATE millipede::millipede)
endif()
