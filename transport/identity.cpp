#include "transport/identity.h"

namespace maglev::transport {

std::string role_of_subject(std::string_view subject) {
  // Both forms: "/O=x/OU=role/CN=y" (X509_NAME_oneline) and "CN=y,OU=role,O=x" (RFC 2253).
  for (const std::string_view key : {"/OU=", ",OU=", "OU="}) {
    const auto at = subject.find(key);
    if (at == std::string_view::npos || (key == "OU=" && at != 0)) continue;
    const auto start = at + key.size();
    const auto end = subject.find_first_of("/,", start);
    return std::string(subject.substr(start, end == std::string_view::npos ? end : end - start));
  }
  return {};
}

std::string subject_for_display(std::string_view subject) {
  if (subject.empty() || subject.front() != '/') return std::string(subject);
  std::string out;
  std::size_t end = subject.size();
  while (end > 0) {
    const std::size_t start = subject.rfind('/', end - 1);
    if (start == std::string_view::npos) break;
    if (end > start + 1) {
      if (!out.empty()) out += ',';
      out += subject.substr(start + 1, end - start - 1);
    }
    end = start;
  }
  return out;
}

}  // namespace maglev::transport
