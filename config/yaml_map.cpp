#include "config/yaml_map.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace maglev::config {

int line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line < 0 ? 0 : mark.line + 1;
}

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path.string(), 0, "", "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

YAML::Node parse_yaml_text(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file, e.mark.line < 0 ? 0 : e.mark.line + 1, "(syntax)", e.msg);
  }
  if (!root.IsMap()) {
    throw ConfigError(file, root.IsDefined() && !root.IsNull() ? line_of(root) : 1, "(root)",
                      "expected a mapping of keys to values");
  }
  return root;
}

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

YamlMap::YamlMap(const YAML::Node& node, std::string file, std::string path, int line)
    : file_(std::move(file)), path_(std::move(path)), line_(line) {
  if (!node.IsMap()) {
    throw ConfigError(file_, line_, path_.empty() ? "(root)" : path_,
                      "expected a mapping of keys to values");
  }
  for (auto it = node.begin(); it != node.end(); ++it) {
    const int key_line = config::line_of(it->first);
    if (!it->first.IsScalar()) {
      throw ConfigError(file_, key_line, path_.empty() ? "(root)" : path_,
                        "keys must be plain names");
    }
    std::string key = it->first.Scalar();
    if (find(key) != nullptr) {
      throw ConfigError(
          file_, key_line, key_path(key),
          "duplicate key (first given on line " + std::to_string(find(key)->line) + ")");
    }
    entries_.push_back(Entry{std::move(key), key_line, it->second});
  }
}

bool YamlMap::has(std::string_view key) const {
  remember(key);
  return find(key) != nullptr;
}

void YamlMap::remember(std::string_view key) const {
  for (const std::string& known : asked_) {
    if (known == key) return;
  }
  asked_.emplace_back(key);
}

std::string YamlMap::key_path(std::string_view key) const {
  if (key.empty()) return path_;
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

int YamlMap::line_of(std::string_view key) const {
  const Entry* entry = find(key);
  return entry != nullptr ? entry->line : line_;
}

YamlMap::Entry* YamlMap::find(std::string_view key) {
  for (Entry& entry : entries_) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

const YamlMap::Entry* YamlMap::find(std::string_view key) const {
  for (const Entry& entry : entries_) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

YamlMap::Entry& YamlMap::require(std::string_view key) {
  remember(key);
  Entry* entry = find(key);
  if (entry == nullptr) fail(key, "missing required key");
  entry->used = true;
  return *entry;
}

void YamlMap::fail(std::string_view key, const std::string& what) const {
  throw ConfigError(file_, line_of(key), key_path(key), what);
}

void YamlMap::fail_at(const YAML::Node& at, const std::string& path,
                      const std::string& what) const {
  const int line = config::line_of(at);
  throw ConfigError(file_, line > 0 ? line : line_, path, what);
}

double YamlMap::number(std::string_view key) {
  const Entry& entry = require(key);
  if (!entry.value.IsScalar()) fail(key, "expected a number");
  double value = 0.0;
  try {
    value = entry.value.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a number, got '" + entry.value.Scalar() + "'");
  }
  if (!std::isfinite(value)) fail(key, "must be a finite number, got " + entry.value.Scalar());
  return value;
}

std::optional<double> YamlMap::optional_number(std::string_view key) {
  remember(key);
  const Entry* entry = find(key);
  if (entry == nullptr || entry->value.IsNull()) {
    if (entry != nullptr) require(key);  // `key:` with no value means "not set"
    return std::nullopt;
  }
  return number(key);
}

double YamlMap::positive_number(std::string_view key, bool zero_allowed) {
  const double value = number(key);
  if (zero_allowed ? value < 0.0 : value <= 0.0) {
    fail(key, std::string("must be ") + (zero_allowed ? ">= 0" : "> 0") + ", got " +
                  format_number(value));
  }
  return value;
}

std::int64_t YamlMap::integer(std::string_view key, std::int64_t min, std::int64_t max) {
  const Entry& entry = require(key);
  if (!entry.value.IsScalar()) fail(key, "expected an integer");
  std::int64_t value = 0;
  try {
    value = entry.value.as<std::int64_t>();
  } catch (const YAML::Exception&) {
    fail(key, "expected an integer, got '" + entry.value.Scalar() + "'");
  }
  if (value < min || value > max) {
    fail(key, "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                  std::to_string(value));
  }
  return value;
}

std::string YamlMap::text(std::string_view key) {
  const Entry& entry = require(key);
  if (!entry.value.IsScalar() || entry.value.Scalar().empty()) fail(key, "expected a name");
  return entry.value.Scalar();
}

std::optional<std::string> YamlMap::optional_text(std::string_view key) {
  if (!has(key)) return std::nullopt;
  return text(key);
}

bool YamlMap::boolean(std::string_view key) {
  const Entry& entry = require(key);
  if (entry.value.IsScalar()) {
    if (entry.value.Scalar() == "true") return true;
    if (entry.value.Scalar() == "false") return false;
  }
  fail(key, "expected true or false");
}

YamlMap YamlMap::map(std::string_view key) {
  const Entry& entry = require(key);
  if (!entry.value.IsMap()) fail(key, "expected a mapping of keys to values");
  return YamlMap(entry.value, file_, key_path(key), entry.line);
}

YAML::Node YamlMap::node(std::string_view key) { return require(key).value; }

void YamlMap::export_lines(std::map<std::string, int, std::less<>>& lines) const {
  if (!path_.empty()) lines[path_] = line_;
  for (const Entry& entry : entries_) lines[key_path(entry.key)] = entry.line;
}

void YamlMap::finish() const {
  for (const Entry& entry : entries_) {
    if (!entry.used) {
      std::string known;
      for (const std::string& name : asked_) known += (known.empty() ? "" : ", ") + name;
      throw ConfigError(file_, entry.line, key_path(entry.key),
                        "unknown key (expected one of: " + known + ")");
    }
  }
}

}  // namespace maglev::config
