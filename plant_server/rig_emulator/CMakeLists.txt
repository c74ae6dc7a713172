# maglev-rig-emulator: the rig I/O board of RIG_PROTOCOL.md on UDP, backed by a simulated plant.
add_library(maglev_rig_device STATIC rig_device.cpp reply_faults.cpp)
target_link_libraries(maglev_rig_device PUBLIC maglev_plant_server PRIVATE maglev_warnings)

add_executable(maglev-rig-emulator main.cpp)
target_link_libraries(maglev-rig-emulator PRIVATE maglev_rig_device maglev_config maglev_warnings)
