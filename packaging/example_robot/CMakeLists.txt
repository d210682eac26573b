# A robot's own project using the installed colav package: the robot side of the colav link
# (the protocol codec and the safety rules) on a base of your own. Build it with
#   cmake -S . -B build && cmake --build build
# after installing colav (or with -DCMAKE_PREFIX_PATH=<where colav is installed>).
cmake_minimum_required(VERSION 3.22)
project(example_robot LANGUAGES CXX)

find_package(colav 0.1 REQUIRED)

add_executable(example_robot robot_base.cpp)
target_link_libraries(example_robot PRIVATE colav::link)
target_compile_options(example_robot PRIVATE -Wall -Wextra)
