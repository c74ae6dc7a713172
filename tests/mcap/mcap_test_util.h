// Helpers shared by the MCAP tests: scratch files and deterministic payloads.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace maglev::mcap::test {

/// Deterministic payload for message `i` of channel `ch`: the length varies
/// (so chunk boundaries fall at odd places) and every byte depends on both.
inline std::vector<uint8_t> payload(uint16_t ch, uint32_t i) {
  std::vector<uint8_t> p(8 + (i * 7 + ch * 13) % 57);
  uint32_t x = 0x9E3779B9u * (i + 1) ^ (ch * 0x85EBCA6Bu);
  for (auto& b : p) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = static_cast<uint8_t>(x);
  }
  return p;
}

/// A per-test scratch directory, removed afterwards.
class ScratchDir : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (auto& c : name) {
      if (c == '/') c = '_';
    }
    dir_ = std::filesystem::temp_directory_path() /
           ("maglev_mcap_" + std::to_string(::getpid()) + "_" + name);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (std::getenv("MAGLEV_MCAP_KEEP") == nullptr) std::filesystem::remove_all(dir_);
  }

  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  static std::vector<uint8_t> slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  static void spit(const std::string& path, const std::vector<uint8_t>& bytes, size_t n) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
  }

  std::filesystem::path dir_;
};

}  // namespace maglev::mcap::test
