# A program built against the installed package: find_package(monocap).
cmake_minimum_required(VERSION 3.22)
project(monocap_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(monocap REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE monocap::monocap)
