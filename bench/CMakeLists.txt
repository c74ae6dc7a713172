# Benchmarks: Google Benchmark for kernels, programs for end-to-end loop figures.
add_executable(udp_pingpong udp_pingpong.cpp)
target_link_libraries(udp_pingpong PRIVATE maglev_transport maglev_warnings)
