# A project outside the tryon tree that uses an installed tryon the way the
# docs say (docs/architecture.md, "Installing, and using tryon from another
# CMake project"). No C++ standard is set here: the targets require C++17.
# tests/install/install_test.sh configures it against a fresh install.
cmake_minimum_required(VERSION 3.22)
project(tryon_consumer LANGUAGES CXX)
find_package(tryon 0.1 CONFIG REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE tryon::verify tryon::io)
