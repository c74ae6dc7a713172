// maglev::testing::LimitMalloc over the allocation hooks of tools/alloc_check.
#include "tests/common/limit_malloc.h"

#include <gtest/gtest.h>

#include "tools/alloc_check/thread_allocations.h"

// ---- The guard ------------------------------------------------------------------------

namespace maglev::testing {

LimitMalloc::LimitMalloc(long max_allocations, std::source_location where)
    : max_(max_allocations), start_(alloc::thread_allocations()), where_(where) {
  alloc::arm();
}

long LimitMalloc::count() const { return alloc::thread_allocations() - start_; }

LimitMalloc::~LimitMalloc() {
  const long allocations = count();
  alloc::disarm();
  if (allocations <= max_) return;
  // Reporting allocates: no guard on this thread (an outer one included) may count it.
  const int armed = alloc::armed_depth();
  alloc::set_armed_depth(0);
  ADD_FAILURE_AT(where_.file_name(), static_cast<int>(where_.line()))
      << "LimitMalloc: " << allocations
      << " heap allocation(s) on this thread while the guard was alive, limit " << max_
      << " (break on malloc/operator new under the guard to find them)";
  alloc::set_armed_depth(armed);
}

}  // namespace maglev::testing
