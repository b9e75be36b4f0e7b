add_executable(bench_dynamics bench_dynamics.cpp)
target_link_libraries(bench_dynamics PRIVATE predyn_dynamics benchmark::benchmark)
target_compile_definitions(bench_dynamics PRIVATE PREDYN_MODELS_DIR="${PROJECT_SOURCE_DIR}/dynamics/models")

add_executable(solver_comparison solver_comparison.cpp)
target_link_libraries(solver_comparison PRIVATE predyn_problems)
target_compile_definitions(solver_comparison PRIVATE PREDYN_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")

add_executable(bench_walking bench_walking.cpp)
target_link_libraries(bench_walking PRIVATE predyn_problems benchmark::benchmark)
target_compile_definitions(bench_walking PRIVATE PREDYN_WALKING_DIR="${PROJECT_SOURCE_DIR}/problems/walking")

add_executable(bench_hand bench_hand.cpp)
target_link_libraries(bench_hand PRIVATE predyn_problems benchmark::benchmark)
target_compile_definitions(bench_hand PRIVATE PREDYN_PROBLEMS_DIR="${PROJECT_SOURCE_DIR}/problems")

add_executable(bench_muscles bench_muscles.cpp)
target_link_libraries(bench_muscles PRIVATE predyn_dynamics benchmark::benchmark)
target_compile_definitions(bench_muscles PRIVATE PREDYN_MODELS_DIR="${PROJECT_SOURCE_DIR}/dynamics/models")

# Garments (issue 7): the sleeve study on a ≥ 2,000-node mesh.
add_executable(bench_cloth bench_cloth.cpp)
target_link_libraries(bench_cloth PRIVATE predyn_problems benchmark::benchmark)
target_compile_definitions(bench_cloth PRIVATE PREDYN_CLOTH_DIR="${PROJECT_SOURCE_DIR}/problems/cloth")

get_property(benchmark_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
foreach(b ${benchmark_targets})
  predyn_use_pch(${b})
endforeach()
