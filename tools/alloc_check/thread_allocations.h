// Per-thread heap allocation counting, for checking that the 10 kHz path allocates nothing: the
// tests' LimitMalloc guard (tests/common/limit_malloc.h) and `controller_node --check-allocations`
// (a plugin's law, checked on every step) both read it.
//
// It sees every heap allocation of an armed thread, not only operator new: malloc, calloc,
// realloc, reallocarray, posix_memalign, aligned_alloc, memalign, valloc, pvalloc and every
// global operator new/new[] (plain, nothrow, aligned). That matters because Eigen allocates
// through std::malloc, so a temporary from a dropped .noalias() never reaches operator new.
//
// The hooks are replacements of those functions (glibc's "Replacing malloc"): they forward to
// glibc's __libc_* allocator, so memory from either side may be freed by the other, and a
// plugin's allocations reach them too. They must be linked into the executable itself, which is
// why maglev_alloc_check is an OBJECT library (tools/alloc_check/CMakeLists.txt). Only armed
// threads count: DDS threads may allocate freely while the loop thread is armed.
#pragma once

namespace maglev::alloc {

/// Starts counting on the calling thread (arms nest).
void arm();
/// Undoes one arm().
void disarm();
/// Allocations the calling thread made while armed, since it started.
long thread_allocations();
/// How many arm() calls are open on this thread; set_armed_depth(0) pauses counting (e.g. while
/// reporting a failure, which allocates) and set_armed_depth(d) resumes it.
int armed_depth();
void set_armed_depth(int depth);

}  // namespace maglev::alloc
