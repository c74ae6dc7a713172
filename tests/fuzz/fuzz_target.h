// What the fuzz targets share: the libFuzzer entry point's signature, and one way to say "this
// input broke a promise of the code under test" that libFuzzer and the gcc replay both count as
// a failure (an abort with the reason on stderr, not an exception a caller could swallow).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace maglev::fuzz {

[[noreturn]] inline void broken(const char* what) {
  std::fprintf(stderr, "fuzz: broken promise: %s\n", what);
  std::abort();
}

/// Like assert(), but kept in release builds: the fuzz and replay builds are RelWithDebInfo.
inline void check(bool ok, const char* what) {
  if (!ok) broken(what);
}

}  // namespace maglev::fuzz
