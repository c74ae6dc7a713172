#maglev_alloc_check : the allocator hooks and per - thread counter(thread_allocations.h).An
#OBJECT library, so that its malloc / operator new replacements are linked into every executable
#that uses it : from a static archive the linker would take them only by accident.
add_library(maglev_alloc_check OBJECT thread_allocations.cpp)
    target_include_directories(maglev_alloc_check PUBLIC ${CMAKE_SOURCE_DIR})
        target_link_libraries(maglev_alloc_check PRIVATE maglev_warnings)
