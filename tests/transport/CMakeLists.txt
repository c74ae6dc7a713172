add_executable(test_transport test_transport.cpp test_loop_helpers.cpp test_thread_guard.cpp
                              test_loop_channel.cpp test_stall_watch.cpp)
target_link_libraries(test_transport PRIVATE maglev_transport GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_transport DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS transport)

# The one seqlock and its users (plant directive, CommandMailbox, ControllerHost status).
add_executable(test_seqlock test_seqlock.cpp ${CMAKE_SOURCE_DIR}/plant_server/command_provenance.cpp)
target_link_libraries(test_seqlock PRIVATE maglev_controller_node GTest::gtest_main maglev_warnings)
gtest_discover_tests(test_seqlock DISCOVERY_TIMEOUT 30 PROPERTIES LABELS transport)

# The same tests under ThreadSanitizer: the seqlock, the mailbox and ControllerHost's hand-over
# are compiled instrumented (the libraries they call into are not, which TSan allows), so a
# plain, non-atomic access racing with the other thread fails the test. `make tsan` runs it alone.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -fsanitize=thread)
set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=thread)
check_cxx_source_compiles("int main() { return 0; }" MAGLEV_HAVE_TSAN)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(MAGLEV_HAVE_TSAN)
  add_executable(test_seqlock_tsan test_seqlock.cpp ${CMAKE_SOURCE_DIR}/controller_node/controller_host.cpp
                                  ${CMAKE_SOURCE_DIR}/plant_server/command_provenance.cpp)
  target_compile_options(test_seqlock_tsan PRIVATE -fsanitize=thread -O1 -g -Wno-tsan)
  target_link_options(test_seqlock_tsan PRIVATE -fsanitize=thread)
  target_link_libraries(test_seqlock_tsan PRIVATE maglev_core maglev_transport GTest::gtest_main maglev_warnings)
  gtest_discover_tests(test_seqlock_tsan TEST_PREFIX tsan. DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS tsan ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1:exitcode=66")
else()
  message(WARNING "the compiler cannot build -fsanitize=thread: test_seqlock_tsan is not built")
endif()
