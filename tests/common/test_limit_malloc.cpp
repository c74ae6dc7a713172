// LimitMalloc sees what it must: malloc and friends, every operator new, Eigen's heap
// temporaries; it passes when nothing allocates and tolerates up to its limit; it ignores
// other threads; it fails with the count.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include "tests/common/limit_malloc.h"

namespace maglev::testing {
namespace {

// Keeps the compiler from eliding an allocation whose result is unused (GCC removes a
// malloc/free or new/delete pair it can see through).
void escape(void* p) { asm volatile("" : : "g"(p) : "memory"); }

TEST(LimitMalloc, NothingAllocatedPasses) {
  LimitMalloc guard;
  double x = 0.0;
  for (int k = 0; k < 1000; ++k) x += 1e-3 * k;
  escape(&x);
  EXPECT_EQ(guard.count(), 0);
}

TEST(LimitMalloc, MallocFails) {
  EXPECT_NONFATAL_FAILURE(
      {
        LimitMalloc guard;
        void* p = std::malloc(64);
        escape(p);
        std::free(p);
      },
      "LimitMalloc: 1 heap allocation(s)");
}

TEST(LimitMalloc, CallocReallocAndAlignedFail) {
  EXPECT_NONFATAL_FAILURE(
      {
        LimitMalloc guard;
        void* p = std::calloc(4, 16);
        escape(p);
        p = std::realloc(p, 4096);
        escape(p);
        std::free(p);
        void* q = nullptr;
        if (posix_memalign(&q, 64, 256) == 0) escape(q);
        std::free(q);
        q = std::aligned_alloc(64, 256);
        escape(q);
        std::free(q);
      },
      "LimitMalloc: 4 heap allocation(s)");
}

TEST(LimitMalloc, EveryOperatorNewFails) {
  EXPECT_NONFATAL_FAILURE(
      {
        LimitMalloc guard;
        ::operator delete(::operator new(8));
        ::operator delete[](::operator new[](8));
        ::operator delete(::operator new(8, std::nothrow));
        ::operator delete[](::operator new[](8, std::nothrow));
        ::operator delete (::operator new (8, std::align_val_t{64}), std::align_val_t{64});
        ::operator delete[](::operator new[](8, std::align_val_t{64}), std::align_val_t{64});
        ::operator delete (::operator new (8, std::align_val_t{64}, std::nothrow),
                           std::align_val_t{64});
        ::operator delete[](::operator new[](8, std::align_val_t{64}, std::nothrow),
                            std::align_val_t{64});
      },
      "LimitMalloc: 8 heap allocation(s)");
}

TEST(LimitMalloc, ContainersFail) {
  EXPECT_NONFATAL_FAILURE(
      {
        LimitMalloc guard;
        auto v = std::make_unique<std::vector<int>>(3);
        escape(v->data());
      },
      "LimitMalloc: 2 heap allocation(s)");
}

// The reason this guard exists: Eigen's dynamic temporaries come from std::malloc, which a
// counting operator new alone never sees.
TEST(LimitMalloc, EigenTemporaryFails) {
  const Eigen::MatrixXd a = Eigen::MatrixXd::Random(8, 8);
  const Eigen::VectorXd x = Eigen::VectorXd::Random(8);
  Eigen::VectorXd y(8);
  {
    LimitMalloc guard;
    y.noalias() = a * x;  // evaluated into y: no temporary
  }
  EXPECT_NONFATAL_FAILURE(
      {
        LimitMalloc guard;
        y = a * x;  // aliasing assumed: a heap temporary, then a copy
      },
      "LimitMalloc: 1 heap allocation(s)");
  escape(y.data());
}

TEST(LimitMalloc, ToleratesUpToItsLimit) {
  LimitMalloc guard(2);
  void* p = std::malloc(16);
  escape(p);
  std::free(p);
  p = std::malloc(16);
  escape(p);
  std::free(p);
  EXPECT_EQ(guard.count(), 2);
}

TEST(LimitMalloc, NestedGuardsEachCount) {
  EXPECT_NONFATAL_FAILURE(
      {
        LimitMalloc outer(1);
        {
          LimitMalloc inner(1);
          void* p = std::malloc(16);
          escape(p);
          std::free(p);
        }
        void* p = std::malloc(16);
        escape(p);
        std::free(p);
      },
      "LimitMalloc: 2 heap allocation(s) on this thread while the guard was alive, limit 1");
}

TEST(LimitMalloc, OtherThreadsDoNotCount) {
  std::atomic<int> phase{0};
  std::thread other([&phase] {
    while (phase.load() != 1) std::this_thread::yield();
    for (int i = 0; i < 100; ++i) {
      void* p = std::malloc(32);
      escape(p);
      std::free(p);
      delete new int(i);
    }
    phase.store(2);
  });
  {
    LimitMalloc guard;
    phase.store(1);
    while (phase.load() != 2) std::this_thread::yield();
    EXPECT_EQ(guard.count(), 0);
  }
  other.join();
}

}  // namespace
}  // namespace maglev::testing
