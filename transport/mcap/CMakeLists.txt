# maglev_mcap: MCAP (https://mcap.dev/spec) writer and reader for recordings,
# plus the maglev-mcap-info inspection tool.

# Users include "transport/mcap/...", so the public include dir is the repo root.
get_filename_component(MAGLEV_MCAP_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)

add_library(maglev_mcap STATIC
  records.cpp
  mcap_writer.cpp
  mcap_reader.cpp
  mcap_verify.cpp
)
target_include_directories(maglev_mcap PUBLIC ${MAGLEV_MCAP_REPO_ROOT})
target_link_libraries(maglev_mcap PUBLIC PkgConfig::ZSTD PRIVATE maglev_warnings)
if(PROJECT_VERSION)
  set(_maglev_mcap_version "${PROJECT_VERSION}")
else()
  set(_maglev_mcap_version "unknown")
endif()
target_compile_definitions(maglev_mcap PRIVATE MAGLEV_MCAP_VERSION="${_maglev_mcap_version}")

add_executable(maglev-mcap-info mcap_info.cpp)
target_link_libraries(maglev-mcap-info PRIVATE maglev_mcap maglev_warnings)
