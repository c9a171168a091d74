# The C99 consumer built the way a CMake engine builds against an installed raypick
# (tests/run points CMAKE_PREFIX_PATH at the install tree).
cmake_minimum_required(VERSION 3.13)
project(raypick_cmake_consumer C)
find_package(raypick 0.3 REQUIRED CONFIG)
add_executable(c99_consumer ../c99_consumer.c)
set_target_properties(c99_consumer PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c99_consumer PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(c99_consumer PRIVATE raypick::raypick m)
