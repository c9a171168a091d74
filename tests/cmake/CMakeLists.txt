# The C99 consumer built the way a CMake engine builds against an installed raypick
# (tests/run points CMAKE_PREFIX_PATH at the install tree).
cmake_minimum_required(VERSION 3.13)
project(raypick_cmake_consumer C)
# 0.2, as engines written against 0.2 ask for it: a later 0.x must be found too.
find_package(raypick 0.2 REQUIRED CONFIG)
if(raypick_VERSION VERSION_LESS 0.6)
  message(FATAL_ERROR "found raypick ${raypick_VERSION}; the consumer calls 0.6's functions")
endif()
add_executable(c99_consumer ../c99_consumer.c)
set_target_properties(c99_consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c99_consumer PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(c99_consumer PRIVATE raypick::raypick m)
