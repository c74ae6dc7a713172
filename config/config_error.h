#pragma once

#include <stdexcept>
#include <string>

namespace maglev::config {

/// A configuration file that cannot be used, reported as "FILE:LINE: KEY: what is wrong" so an
/// operator can jump straight to the offending line. Every load_* function throws only this
/// (syntax errors, unknown keys, wrong types, out-of-range values, inconsistent designs), so a
/// process can turn any bad file into one clear message and a non-zero exit without crashing. The
/// parts are kept separately for tests and tools; line is 1-based, 0 when the file is unreadable.
struct ConfigError : std::runtime_error {
  ConfigError(std::string file_in, int line_in, std::string key_in, const std::string& what)
      : std::runtime_error(format(file_in, line_in, key_in, what)),
        file(std::move(file_in)),
        line(line_in),
        key(std::move(key_in)) {}

  std::string file;
  int line;
  std::string key;

 private:
  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& what) {
    std::string text = file;
    if (line > 0) text += ":" + std::to_string(line);
    text += ": " + (key.empty() ? std::string("(file)") : key) + ": " + what;
    return text;
  }
};

}  // namespace maglev::config
