# A downstream project built against an installed predyn (tests/CMakeLists.txt: test_consumer).
cmake_minimum_required(VERSION 3.25)
project(predyn_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(predyn 0.1 CONFIG REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE predyn::problems)
target_compile_definitions(consumer PRIVATE PREDYN_DATA="${predyn_DATA_DIR}")
