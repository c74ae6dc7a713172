# The SVG drawing parts (panels, axes, decimated traces) on their own, with no dependency, so tools
# that draw but do not read recordings (maglev-layout) share them without linking DDS.
add_library(maglev_svg STATIC svg_panel.cpp)
target_include_directories(maglev_svg PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_svg PRIVATE maglev_warnings)
add_library(maglev_review STATIC step_metrics.cpp recording.cpp summary.cpp svg_plot.cpp recover.cpp
                          recording_index.cpp compare.cpp foxglove_layout.cpp)
target_include_directories(maglev_review PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_review PUBLIC maglev_transport maglev_mcap maglev_svg PRIVATE nlohmann_json::nlohmann_json maglev_warnings)
# The sensitivity estimate reads the recorded scenario and builds controllers through the
# registry, so it needs config (yaml-cpp); kept apart so maglev_review's other users (the
# gateway) do not link it.
add_library(maglev_review_sensitivity STATIC sensitivity.cpp sensitivity_model.cpp)
target_link_libraries(maglev_review_sensitivity PUBLIC maglev_review maglev_config maglev_design
                      PRIVATE maglev_warnings)
add_executable(maglev-review main.cpp)
target_link_libraries(maglev-review PRIVATE maglev_review maglev_review_sensitivity maglev_warnings)
