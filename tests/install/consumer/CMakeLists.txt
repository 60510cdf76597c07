# A program outside the ddmr tree that uses an installed ddmr through its CMake package.
cmake_minimum_required(VERSION 3.22)
project(ddmr_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(ddmr REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ddmr::ddmr)
