# A program that uses cfverify as an installed package: what a user's own CMake project does.
# Built and run by the test `install_consumer` (cmake/consumer_test.cmake) against a fresh
# install of the library.
cmake_minimum_required(VERSION 3.22)
project(cfverify_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(cfverify 0.1 REQUIRED)
add_executable(cube_on_table cube_on_table.cc)
target_link_libraries(cube_on_table PRIVATE cfverify::graph cfverify::contact)
