# Benchmarks: Google Benchmark for kernels, programs for end-to-end loop figures.
add_executable(udp_pingpong udp_pingpong.cpp)
target_link_libraries(udp_pingpong PRIVATE maglev_transport maglev_warnings)
# What a system call and a thread or process wake-up cost here: the loop budget's unit.
add_executable(wakeup_cost wakeup_cost.cpp)
target_link_libraries(wakeup_cost PRIVATE maglev_transport maglev_warnings Threads::Threads)

# One 100 µs tick of every rig in config/rigs (target ≤ 20 µs), next to the issue-2 ball.
add_executable(plant_tick_bench plant_tick_bench.cpp)
target_link_libraries(plant_tick_bench PRIVATE maglev_config benchmark::benchmark maglev_warnings)
# One controller tick (track + step) of PID, state-space, servo and PD next to baselines.
add_executable(controller_step_bench controller_step_bench.cpp)
target_link_libraries(controller_step_bench PRIVATE maglev_core benchmark::benchmark maglev_warnings)
# One H-inf DIA synthesis (paper 001, gamma = 1) and one gamma bisection next to one solve_care.
add_executable(dia_synthesis_bench dia_synthesis_bench.cpp)
target_link_libraries(dia_synthesis_bench PRIVATE maglev_design benchmark::benchmark maglev_warnings)
# One rig I/O frame exchange (UdpRig <-> RigDevice) over loopback, next to udp_pingpong's floor.
add_executable(rig_io_roundtrip rig_io_roundtrip.cpp)
target_link_libraries(rig_io_roundtrip PRIVATE maglev_rig_device maglev_config maglev_warnings)
# One evaluation of paper 003's layout objective (superposed, as the GA does it) next to a direct
# FDM solve of the same layout, and one whole GA run (issue 16).
add_executable(layout_objective_bench layout_objective_bench.cpp)
target_link_libraries(layout_objective_bench PRIVATE maglev_layout benchmark::benchmark maglev_warnings)
