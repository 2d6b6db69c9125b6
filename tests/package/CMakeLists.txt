# A consumer of the installed coevo package: what a user's project looks like. Built and run by
# the ctest `package.consumer` (tests/package/run.cmake) against a fresh `cmake --install` of the
# build tree; by hand:
#   cmake --install build --prefix P && cmake -S tests/package -B B -DCMAKE_PREFIX_PATH=P
cmake_minimum_required(VERSION 3.21)
project(coevo_consumer LANGUAGES CXX)
set(CMAKE_CXX_EXTENSIONS OFF)
find_package(coevo CONFIG REQUIRED)
add_executable(app main.cpp)
target_link_libraries(app PRIVATE coevo::coevo)
