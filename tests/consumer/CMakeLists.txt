# A project outside lspbd that uses the installed package, as a user would.
cmake_minimum_required(VERSION 3.25)
project(lspbd_consumer LANGUAGES CXX)
find_package(lspbd 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lspbd::lspbd)
