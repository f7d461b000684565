# A program outside the project that uses an installed anemone.
cmake_minimum_required(VERSION 3.25)
project(anemone_consumer LANGUAGES CXX)
find_package(anemone 0.1 CONFIG REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE anemone::anemone anemone::scene)
