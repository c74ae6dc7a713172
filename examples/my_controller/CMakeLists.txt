# An out-of-tree controller plugin built against the installed maglev-hil SDK:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<SDK prefix>   (not needed for /usr)
#   cmake --build build
# gives build/maglev_controller_lead_lag.so, which controller_node loads for `type: lead_lag`
# (README.md).
cmake_minimum_required(VERSION 3.25)
project(my_controller VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)  # it runs at 10 kHz
endif()

find_package(maglev_hil 0.1 REQUIRED)

# Output name maglev_controller_lead_lag.so; `cmake --install build` puts it in
# <prefix>/lib/maglev_hil/plugins, where controller_node of the same prefix looks.
maglev_add_controller_plugin(lead_lag SOURCES lead_lag.cpp plugin.cpp)
# c2d and the sampled closed loop that build() checks.
target_link_libraries(lead_lag PRIVATE maglev_hil::design)
target_compile_options(lead_lag PRIVATE -Wall -Wextra -Wpedantic)

# build/lead_lag.yaml: the controller file with its rig in the SDK's share/, so that it loads
# wherever this directory was copied to (lead_lag.yaml's own ../../config/rigs/ball.yaml holds
# where it ships: in the repository and in <prefix>/share/maglev_hil/examples).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS lead_lag.yaml)
file(READ lead_lag.yaml controller_file)
string(REPLACE "rig: ../../config/rigs/ball.yaml"
               "rig: ${MAGLEV_HIL_PREFIX}/share/maglev_hil/config/rigs/ball.yaml"
               controller_file "${controller_file}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/lead_lag.yaml "${controller_file}")

