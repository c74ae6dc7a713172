#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/config_error.h"

namespace maglev::config {

/// Parses a YAML file into a node, turning unreadable files and syntax errors into ConfigError.
YAML::Node parse_yaml_text(const std::string& text, const std::string& file);
/// Reads a whole file; throws ConfigError (line 0) when it cannot be opened.
std::string read_text_file(const std::filesystem::path& path);
/// Formats a double for messages without trailing noise (e.g. "0.0016", "-30").
std::string format_number(double value);

/// One YAML mapping being read into a parameter struct. Strict by construction: every key must be
/// asked for exactly once, and finish() rejects whatever was not (a typo such as `mas_kg` must not
/// silently leave the default in place); duplicate keys, which yaml-cpp would accept, are refused
/// on construction. Every error names the file, the line of the key (or of the enclosing mapping
/// for a missing key) and the dotted key path, e.g. "ball.mass_kg".
class YamlMap {
 public:
  /// `node` must be a mapping; `path` is the dotted prefix ("" at the root) and `line` the 1-based
  /// line of the key that owns the mapping (used for missing keys).
  YamlMap(const YAML::Node& node, std::string file, std::string path, int line);

  const std::string& file() const { return file_; }
  bool has(std::string_view key) const;
  /// Dotted path of a key in this map, e.g. "guard.hold_ticks".
  std::string key_path(std::string_view key) const;
  /// Line of the key, or of this mapping when the key is absent.
  int line_of(std::string_view key) const;

  /// Required finite real number.
  double number(std::string_view key);
  std::optional<double> optional_number(std::string_view key);
  /// Required finite number > 0 (≥ 0 with positive_number(key, true)).
  double positive_number(std::string_view key, bool zero_allowed = false);
  /// Required integer in [min, max].
  std::int64_t integer(std::string_view key, std::int64_t min, std::int64_t max);
  /// Required scalar string (non-empty).
  std::string text(std::string_view key);
  std::optional<std::string> optional_text(std::string_view key);
  /// Required `true` or `false` (YAML 1.1's yes/no/on/off are refused: a rig file should read
  /// the same to every parser and every person).
  bool boolean(std::string_view key);
  /// Required nested mapping.
  YamlMap map(std::string_view key);
  /// Required raw node (sequences); the caller checks its shape with fail_at().
  YAML::Node node(std::string_view key);

  /// Throws ConfigError at the key's line.
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  /// Throws ConfigError at `at`'s line for an arbitrary key path (elements of sequences).
  [[noreturn]] void fail_at(const YAML::Node& at, const std::string& key_path,
                            const std::string& what) const;
  /// Rejects every key that was not asked for.
  void finish() const;
  /// Adds "dotted.key" → line for every key of this mapping, so checks made after loading (a
  /// design against its rig) can still point at the line.
  void export_lines(std::map<std::string, int, std::less<>>& lines) const;

 private:
  struct Entry {
    std::string key;
    int line;
    YAML::Node value;
    bool used = false;
  };
  Entry* find(std::string_view key);
  const Entry* find(std::string_view key) const;
  Entry& require(std::string_view key);
  void remember(std::string_view key) const;

  std::string file_;
  std::string path_;
  int line_;
  std::vector<Entry> entries_;
  mutable std::vector<std::string> asked_;  ///< every key the reader looked for, for messages
};

/// Line (1-based) of a node, or 0 when yaml-cpp has none.
int line_of(const YAML::Node& node);

}  // namespace maglev::config
