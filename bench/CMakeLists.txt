# Google Benchmark programs for the library's building blocks. The headline
# figures (renderer, Embree ceiling, env batch) come from `nmc bench render`.
add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE nmc::lib benchmark::benchmark)
