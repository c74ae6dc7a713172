# plant_server: the rig backend (simulator or real I/O), the 10 kHz loop and its local guard.
add_library(maglev_plant_server STATIC plant_loop.cpp plant_node.cpp command_provenance.cpp rig_frames.cpp udp_rig.cpp disturbed_rig.cpp)
target_include_directories(maglev_plant_server PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_plant_server PUBLIC maglev_core maglev_transport PRIVATE maglev_warnings)
# Rig file → loop settings, PlantInfo, backend and fallback (what main.cpp wires together).
add_library(maglev_plant_setup STATIC plant_setup.cpp)
target_link_libraries(maglev_plant_setup PUBLIC maglev_plant_server maglev_config PRIVATE maglev_warnings)

add_executable(plant_server main.cpp)
target_link_libraries(plant_server PRIVATE maglev_plant_setup spdlog::spdlog maglev_warnings)

add_subdirectory(rig_emulator)
