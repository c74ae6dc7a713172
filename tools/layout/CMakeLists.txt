# maglev-layout: paper 003's magnet-layout GA study (README.md). The library holds the parts the
# tests reach (study, files, figures, rig writer); main.cpp wires them.
add_library(maglev_layout_tool STATIC study.cpp study_files.cpp figures.cpp rig_writer.cpp
                                      progress.cpp)
target_include_directories(maglev_layout_tool PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(maglev_layout_tool PUBLIC maglev_layout maglev_config maglev_svg
                      Threads::Threads PRIVATE maglev_warnings)
add_executable(maglev-layout main.cpp)
target_link_libraries(maglev-layout PRIVATE maglev_layout_tool maglev_warnings)
