# Tests for transport/mcap: GoogleTest unit tests and a conformance check
# against the official TypeScript MCAP reader (@mcap/core).

add_executable(test_mcap
  test_mcap_roundtrip.cpp
  test_mcap_recovery.cpp
  test_mcap_checksums.cpp
)
target_link_libraries(test_mcap PRIVATE GTest::gtest_main maglev_mcap maglev_warnings)
include(GoogleTest)
gtest_discover_tests(test_mcap DISCOVERY_TIMEOUT 30)

# Conformance: files written by our Writer must be read identically by the
# official TypeScript reader (independent of our own Reader). npm packages are
# installed into the build tree; the test skips when node/npm or the registry
# are unavailable.
add_executable(mcap_conformance_writer conformance_writer.cpp)
target_link_libraries(mcap_conformance_writer PRIVATE maglev_mcap maglev_warnings)
add_test(NAME mcap_conformance_typescript
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/conformance/run_conformance.sh
          $<TARGET_FILE:mcap_conformance_writer>
          ${CMAKE_CURRENT_SOURCE_DIR}/conformance
          ${CMAKE_CURRENT_BINARY_DIR}/conformance)
set_tests_properties(mcap_conformance_typescript PROPERTIES
  SKIP_RETURN_CODE 77
  TIMEOUT 120
  LABELS "mcap;conformance")
