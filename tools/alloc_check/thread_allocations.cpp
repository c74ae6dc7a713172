// The allocation hooks behind maglev::alloc (thread_allocations.h).
//
// Every replaced function counts one allocation on the calling thread when it is armed there,
// then forwards to glibc's own allocator (__libc_*). The count is a thread_local integer with
// constant initialisation in the executable's static TLS block (initial-exec): touching it never
// calls into the allocator, and the forwarding targets are glibc's internal entry points, which
// do not call back into malloc. So a hook cannot recurse, and an operator new counts exactly once
// (it goes to __libc_malloc, not to our malloc). Unarmed, a hook costs one TLS load.
#include "tools/alloc_check/thread_allocations.h"

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

#if !defined(__GLIBC__)
#error "limit_malloc.cpp forwards to glibc's __libc_* allocator; port it for this C library"
#endif

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void* __libc_valloc(std::size_t size);
void* __libc_pvalloc(std::size_t size);
}

namespace {

struct ThreadCounter {
  int armed;  // arm() calls not yet disarmed on this thread (they may nest)
  long allocations;
};
__attribute__((tls_model("initial-exec"))) constinit thread_local ThreadCounter t_counter{0, 0};

inline void count_one() {
  if (t_counter.armed > 0) ++t_counter.allocations;
}

void* new_with_handler(std::size_t size, std::size_t alignment) {
  if (size == 0) size = 1;
  for (;;) {
    count_one();  // every attempt: a retry after the new_handler is another allocation call
    void* p = alignment == 0 ? __libc_malloc(size) : __libc_memalign(alignment, size);
    if (p != nullptr) return p;
    const std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void* new_nothrow(std::size_t size, std::size_t alignment) noexcept {
  try {
    return new_with_handler(size, alignment);
  } catch (...) {
    return nullptr;
  }
}

bool valid_alignment(std::size_t alignment) {
  return alignment != 0 && (alignment & (alignment - 1)) == 0;
}

}  // namespace

// ---- The C allocation functions ---------------------------------------------------------

extern "C" {

void* malloc(std::size_t size) noexcept {
  count_one();
  return __libc_malloc(size);
}

void* calloc(std::size_t count, std::size_t size) noexcept {
  count_one();
  return __libc_calloc(count, size);
}

void* realloc(void* p, std::size_t size) noexcept {
  count_one();  // a realloc may move the block: on the 10 kHz path it is an allocation
  return __libc_realloc(p, size);
}

void* reallocarray(void* p, std::size_t count, std::size_t size) noexcept {
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(count, size, &bytes)) {
    errno = ENOMEM;
    return nullptr;
  }
  count_one();
  return __libc_realloc(p, bytes);
}

void free(void* p) noexcept { __libc_free(p); }

void* memalign(std::size_t alignment, std::size_t size) noexcept {
  count_one();
  return __libc_memalign(alignment, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  count_one();
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  if (!valid_alignment(alignment) || alignment % sizeof(void*) != 0) return EINVAL;
  count_one();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}

void* valloc(std::size_t size) noexcept {
  count_one();
  return __libc_valloc(size);
}

void* pvalloc(std::size_t size) noexcept {
  count_one();
  return __libc_pvalloc(size);
}

}  // extern "C"

// ---- The global operator new/delete ----------------------------------------------------

void* operator new(std::size_t size) { return new_with_handler(size, 0); }
void* operator new[](std::size_t size) { return new_with_handler(size, 0); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return new_nothrow(size, 0);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return new_nothrow(size, 0);
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return new_with_handler(size, static_cast<std::size_t>(alignment));
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return new_with_handler(size, static_cast<std::size_t>(alignment));
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return new_nothrow(size, static_cast<std::size_t>(alignment));
}
void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return new_nothrow(size, static_cast<std::size_t>(alignment));
}

void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  __libc_free(p);
}

// ---- The counter ----------------------------------------------------------------------

namespace maglev::alloc {

void arm() { ++t_counter.armed; }
void disarm() { --t_counter.armed; }
int armed_depth() { return t_counter.armed; }
void set_armed_depth(int depth) { t_counter.armed = depth; }
long thread_allocations() { return t_counter.allocations; }

}  // namespace maglev::alloc
