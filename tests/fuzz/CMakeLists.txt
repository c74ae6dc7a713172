# Fuzz targets (README.md). One source per target, built two ways from the same file:
#  - normal (gcc) build: fuzz_<name>_replay, the target plus replay_main.cpp, registered as the
#    ctest Fuzz.ReplayCorpus.<name> that replays corpus/<name>/ on every `make test`;
#  - MAGLEV_FUZZ=ON (clang, tests/fuzz/run.sh): fuzz_<name>, linked with libFuzzer.
# The targets compile rig_frames.cpp and supervisor/config.cpp themselves rather than linking
# maglev_plant_server / maglev_supervisor, whose DDS code the fuzz build would otherwise have to
# compile with sanitizers too.
set(MAGLEV_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# The MCAP seeds are binary files the project's own writer makes, so they are generated into
# the build tree (fuzz_make_seeds) instead of being kept in git; the replay test and run.sh add
# them to corpus/mcap_reader/ (which keeps the reproducers found so far).
set(MAGLEV_FUZZ_SEEDS ${CMAKE_BINARY_DIR}/fuzz-seeds)
add_executable(fuzz_make_seeds make_seeds.cpp ${CMAKE_SOURCE_DIR}/plant_server/rig_frames.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(fuzz_make_seeds PRIVATE maglev_mcap maglev_core maglev_warnings)
add_custom_command(
  OUTPUT ${MAGLEV_FUZZ_SEEDS}/mcap_reader/seed_zstd.mcap
  COMMAND fuzz_make_seeds ${MAGLEV_FUZZ_SEEDS}
  DEPENDS fuzz_make_seeds
  COMMENT "fuzz seeds (MCAP files by the project's writer)")
add_custom_target(fuzz_seeds ALL DEPENDS ${MAGLEV_FUZZ_SEEDS}/mcap_reader/seed_zstd.mcap)

function(maglev_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  if(MAGLEV_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} fuzz_${name}.cpp ${ARG_SOURCES})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target fuzz_${name}_replay)
    add_executable(${target} fuzz_${name}.cpp replay_main.cpp ${ARG_SOURCES})
    set(dirs ${MAGLEV_FUZZ_CORPUS}/${name})
    if(name STREQUAL "mcap_reader")
      list(APPEND dirs ${MAGLEV_FUZZ_SEEDS}/mcap_reader)
    endif()
    add_test(NAME Fuzz.ReplayCorpus.${name} COMMAND ${target} ${dirs})
    set_tests_properties(Fuzz.ReplayCorpus.${name} PROPERTIES TIMEOUT 120 LABELS fuzz)
  endif()
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} maglev_warnings)
  set_property(GLOBAL APPEND PROPERTY MAGLEV_FUZZ_TARGETS ${target})
endfunction()

maglev_fuzz_target(rig_yaml LIBS maglev_config)
maglev_fuzz_target(controller_yaml LIBS maglev_config)
maglev_fuzz_target(scenario LIBS maglev_config)
# maglev_idl for the generated maglev.h (msg::MAX_ID_LENGTH) that supervisor/config.cpp reads.
maglev_fuzz_target(supervisor_config SOURCES ${CMAKE_SOURCE_DIR}/supervisor/config.cpp
                   LIBS maglev_config maglev_idl)
maglev_fuzz_target(mcap_reader LIBS maglev_mcap)
maglev_fuzz_target(rig_frames SOURCES ${CMAKE_SOURCE_DIR}/plant_server/rig_frames.cpp
                   LIBS maglev_core)

# `cmake --build <dir> --target fuzz_targets` builds every target of this build's kind.
get_property(_maglev_fuzz_targets GLOBAL PROPERTY MAGLEV_FUZZ_TARGETS)
add_custom_target(fuzz_targets DEPENDS ${_maglev_fuzz_targets})
