#pragma once

// Helpers for the config tests: the shipped files, and bad variants of them written to a
// temporary directory so that errors can be checked for file, line and key.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "config/config_error.h"
#include "config/yaml_map.h"

namespace maglev::config::testing {

inline std::filesystem::path source_dir() { return MAGLEV_SOURCE_DIR; }
inline std::filesystem::path shipped_rig() { return source_dir() / "config/rigs/ball.yaml"; }
inline std::filesystem::path shipped_controller(const std::string& name) {
  return source_dir() / "config/controllers" / name;
}

/// A per-process scratch directory, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("maglev_config_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto file = path_ / name;
    std::ofstream(file) << text;
    return file;
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// `text` with the first occurrence of `from` replaced by `to` (fails the test if absent).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test fixture: '" << from << "' not in the file";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// 1-based line of the first occurrence of `needle`.
inline int line_containing(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

/// The shipped rig with its relative fallback path made absolute, so it can live in a temp dir.
inline std::string portable_rig_text() {
  return replaced(read_text_file(shipped_rig()), "../controllers/ball_pd.yaml",
                  shipped_controller("ball_pd.yaml").string());
}

/// A shipped controller with its relative rig path made absolute.
inline std::string portable_controller_text(const std::string& name) {
  return replaced(read_text_file(shipped_controller(name)), "../rigs/ball.yaml",
                  shipped_rig().string());
}

/// Runs `load` and checks that it throws a ConfigError for `key` at `line` of `file`, whose
/// message contains `what`.
template <class Load>
void expect_config_error(Load load, const std::filesystem::path& file, int line,
                         const std::string& key, const std::string& what) {
  try {
    load();
    ADD_FAILURE() << "no ConfigError (expected " << key << ": " << what << ")";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file, file.string()) << e.what();
    EXPECT_EQ(e.line, line) << e.what();
    EXPECT_EQ(e.key, key) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    const std::string prefix = file.string() + ":" + std::to_string(line) + ": " + key + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
  }
}

}  // namespace maglev::config::testing
