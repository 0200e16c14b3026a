# A pipeline's project, as a user writes it: find the installed sdfcloth package and link it.
cmake_minimum_required(VERSION 3.20)
project(sdfcloth_consumer LANGUAGES CXX)
find_package(sdfcloth 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sdfcloth::sdfcloth)
