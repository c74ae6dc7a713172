# Tests for transport/mcap: GoogleTest unit tests and a conformance check
# against the official TypeScript MCAP reader (@mcap/core).

add_executable(test_mcap
  test_mcap_roundtrip.cpp
  test_mcap_recovery.cpp
)
target_link_libraries(test_mcap PRIVATE GTest::gtest_main maglev_mcap maglev_warnings)
include(GoogleTest)
gtest_discover_tests(test_mcap DISCOVERY_TIMEOUT 30)
