// A scoped allocation guard for the 10 kHz path (after Drake's test_utilities/limit_malloc.h):
//
//     {
//       maglev::testing::LimitMalloc guard;  // at most 0 allocations on this thread from here
//       plant.advance(u, Ts);
//     }  // more than the limit: the test fails with the count
//
// It sees every heap allocation of the guarding thread, not only operator new: malloc, calloc,
// realloc, reallocarray, posix_memalign, aligned_alloc, memalign, valloc, pvalloc and every
// global operator new/new[] (plain, nothrow, aligned). That matters because Eigen allocates
// through std::malloc, so a temporary from a dropped .noalias() never reaches operator new.
//
// The hooks are replacements of those functions (glibc's "Replacing malloc"): they forward
// to glibc's __libc_* allocator, so memory from either side may be freed by the other. They
// must be linked into the executable itself, which is why maglev_test_alloc is an OBJECT
// library (tests/common/CMakeLists.txt). Only the guarding thread counts: DDS listener and
// gtest threads may allocate freely while a guard is alive.
#pragma once

#include <source_location>

namespace maglev::testing {

class LimitMalloc {
 public:
  /// Arms the guard on the calling thread; `max_allocations` is the number tolerated. The
  /// failure names `where` (the guard's declaration), not this library.
  explicit LimitMalloc(long max_allocations = 0,
                       std::source_location where = std::source_location::current());
  /// Disarms, then fails the current test (ADD_FAILURE, non-fatal) when over the limit.
  ~LimitMalloc();
  LimitMalloc(const LimitMalloc&) = delete;
  LimitMalloc& operator=(const LimitMalloc&) = delete;

  /// Allocations this thread made since construction.
  long count() const;
  long max_allocations() const { return max_; }

 private:
  long max_;
  long start_;  // the thread's allocation count at construction (guards may nest)
  std::source_location where_;
};

}  // namespace maglev::testing
