// The MCAP reader on arbitrary bytes, used the way the review tools use it: open (summary or
// recovery scan), every message, every chunk with its message indexes, and the full verify().
// Reader takes a path, so each input is written to one memfd, reopened through /proc/self/fd:
// no temp files to leak between millions of runs.
#include <sys/mman.h>
#include <unistd.h>

#include <stdexcept>
#include <string>

#include "tests/fuzz/fuzz_target.h"
#include "transport/mcap/mcap_reader.h"

namespace {

int input_fd() {
  static const int fd = ::memfd_create("fuzz_mcap_reader", MFD_CLOEXEC);
  if (fd < 0) maglev::fuzz::broken("memfd_create failed");
  return fd;
}

void write_input(const std::uint8_t* data, std::size_t size) {
  const int fd = input_fd();
  if (::ftruncate(fd, 0) != 0) maglev::fuzz::broken("ftruncate failed");
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pwrite(fd, data + done, size - done, static_cast<off_t>(done));
    if (n <= 0) maglev::fuzz::broken("pwrite failed");
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  write_input(data, size);
  const std::string path = "/proc/self/fd/" + std::to_string(input_fd());
  try {
    maglev::mcap::Reader reader(path);
    std::size_t bytes = 0;
    reader.for_each_message(
        [&bytes](const maglev::mcap::Channel&, const maglev::mcap::MessageView& m) {
          bytes += m.data.size();
        });
    for (const maglev::mcap::ChunkIndex& chunk : reader.chunk_indexes()) {
      // Each chunk on its own, so one bad chunk does not hide what the others would do.
      try {
        const std::vector<std::uint8_t> records = reader.read_chunk(chunk);
        for (const auto& [channel, entries] : reader.read_message_indexes(chunk)) {
          for (const maglev::mcap::MessageIndexEntry& entry : entries) {
            bytes += reader.message_at(records, entry.offset, chunk).data.size();
          }
        }
      } catch (const maglev::mcap::FormatError&) {
      }
    }
    (void)reader.verify();
    (void)bytes;
  } catch (const std::runtime_error&) {
    // FormatError, or the I/O errors mcap_reader.h documents as std::runtime_error.
  }
  return 0;
}
