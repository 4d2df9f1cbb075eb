# A project outside blowout that uses the installed package: the physics layer only.
cmake_minimum_required(VERSION 3.25)
project(blowout_consumer LANGUAGES CXX)

find_package(blowout 0.1 REQUIRED COMPONENTS model)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE blowout::model)
