# maglev_test_alloc: the one allocation guard of all tests (limit_malloc.h), with the hooks of
# tools/alloc_check compiled in. An OBJECT library, so that the malloc/operator new replacements
# are linked into every executable that uses it: from a static archive the linker would take
# them only by accident.
add_library(maglev_test_alloc OBJECT limit_malloc.cpp
                                     ${CMAKE_SOURCE_DIR}/tools/alloc_check/thread_allocations.cpp)
target_link_libraries(maglev_test_alloc PUBLIC GTest::gtest PRIVATE maglev_warnings)
target_include_directories(maglev_test_alloc PUBLIC ${CMAKE_SOURCE_DIR})

# The guard really sees malloc, operator new and Eigen, and only on the guarding thread.
add_executable(test_limit_malloc test_limit_malloc.cpp)
target_link_libraries(test_limit_malloc PRIVATE maglev_test_alloc Eigen3::Eigen GTest::gtest_main
                                                maglev_warnings)
gtest_discover_tests(test_limit_malloc DISCOVERY_TIMEOUT 30 PROPERTIES LABELS common)
