// The bounds of the IDL fields the supervisor truncates (or caps) equal the constants its
// code uses. fastddsgen 2.3 cannot take a module constant as a bound, so the structs keep
// literals (string<31>, sequence<Trip, 8>); this test reads them from the IDL text compiled
// into the binaries and fails when a literal and its constant part ways. (The string bounds
// are also static_asserted against the generated types in supervisor/wire_bounds.h; the
// sequences are std::vector there, so only this test sees their bound.)
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <optional>
#include <regex>
#include <string>

#include "supervisor/wire_bounds.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {
namespace {

std::string without_comments(std::string text) {
  return std::regex_replace(text, std::regex(R"(//[^\n]*)"), "");
}

/// The text between `struct <name> {` and its closing `};` (IDL structs here do not nest).
std::optional<std::string> struct_body(const std::string& idl, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(idl, m, std::regex(R"(\bstruct\s+)" + name + R"(\s*\{([^}]*)\})"))) {
    return std::nullopt;
  }
  return m[1].str();
}

/// The bound of member `field` declared as `string<N> field;` or `sequence<T, N> field;`.
std::optional<std::uint64_t> member_bound(const std::string& body, const std::string& field) {
  std::smatch m;
  const std::regex declaration(R"((?:string\s*<\s*(\d+)\s*>|sequence\s*<[^;]*,\s*(\d+)\s*>)\s+)" +
                               field + R"(\s*;)");
  if (!std::regex_search(body, m, declaration)) return std::nullopt;
  return std::stoull(m[1].matched ? m[1].str() : m[2].str());
}

/// The value of `const unsigned long <name> = N;`, to prove the constants the C++ uses are
/// the ones in this same text.
std::optional<std::uint64_t> constant(const std::string& idl, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(
          idl, m, std::regex(R"(const\s+unsigned\s+long\s+)" + name + R"(\s*=\s*(\d+)\s*;)"))) {
    return std::nullopt;
  }
  return std::stoull(m[1].str());
}

struct Bound {
  const char* type;
  const char* field;
  std::uint64_t expected;  ///< the constant the supervisor truncates or caps to
};

// Every field the supervisor cuts a string or a list to before writing it.
const Bound kBounds[] = {
    {"ControllerStatus", "controller_id", msg::MAX_ID_LENGTH},
    {"ControllerStatus", "origin", msg::MAX_ORIGIN_LENGTH},
    {"SupervisorDirective", "active_controller_id", msg::MAX_ID_LENGTH},
    {"SupervisorDirective", "lockstep_wait_keys", msg::MAX_LOCKSTEP_WAIT_KEYS},
    {"Trip", "subject", msg::MAX_ID_LENGTH},
    {"Trip", "detail", msg::MAX_DETAIL_LENGTH},
    {"SupervisorState", "active_controller_id", msg::MAX_ID_LENGTH},
    {"SupervisorState", "latched_trips", msg::MAX_LATCHED_TRIPS},
    {"SupervisorState", "recording_path", msg::MAX_TEXT_LENGTH},
    {"SupervisorState", "recording_error", msg::MAX_TEXT_LENGTH},
    {"SupervisorEvent", "subject", msg::MAX_ID_LENGTH},
    {"SupervisorEvent", "text", msg::MAX_TEXT_LENGTH},
    {"SupervisorRequest", "argument", msg::MAX_ID_LENGTH},
    {"SupervisorRequest", "requester", msg::MAX_REQUESTER_LENGTH},
};

TEST(IdlBounds, EveryFieldTheSupervisorTruncatesHasTheBoundOfItsConstant) {
  const std::string idl = without_comments(msg::kIdlText);
  for (const auto& b : kBounds) {
    SCOPED_TRACE(std::string(b.type) + "." + b.field);
    const auto body = struct_body(idl, b.type);
    ASSERT_TRUE(body) << "struct not found in the IDL text";
    const auto bound = member_bound(*body, b.field);
    ASSERT_TRUE(bound) << "no bounded string/sequence member of that name";
    EXPECT_EQ(*bound, b.expected);
  }
}

TEST(IdlBounds, TheConstantsAreTheIdlsOwn) {
  const std::string idl = without_comments(msg::kIdlText);
  const std::map<std::string, std::uint64_t> compiled = {
      {"MAX_ID_LENGTH", msg::MAX_ID_LENGTH},
      {"MAX_DETAIL_LENGTH", msg::MAX_DETAIL_LENGTH},
      {"MAX_TEXT_LENGTH", msg::MAX_TEXT_LENGTH},
      {"MAX_REQUESTER_LENGTH", msg::MAX_REQUESTER_LENGTH},
      {"MAX_ORIGIN_LENGTH", msg::MAX_ORIGIN_LENGTH},
      {"MAX_LATCHED_TRIPS", msg::MAX_LATCHED_TRIPS},
      {"MAX_LOCKSTEP_WAIT_KEYS", msg::MAX_LOCKSTEP_WAIT_KEYS}};
  for (const auto& [name, value] : compiled) {
    EXPECT_EQ(constant(idl, name), value) << name;
  }
}

// The parser itself: it must see a changed literal, or the test above proves nothing.
TEST(IdlBounds, ParserReadsStringAndSequenceBounds) {
  const std::string idl = without_comments(
      "struct A { string<12> name;  // a comment: string<99> name;\n"
      "  sequence<string<15>, 7> names; sequence<unsigned long, 3> keys; };\n"
      "struct B { string<5> name; };");
  const auto a = struct_body(idl, "A");
  ASSERT_TRUE(a);
  EXPECT_EQ(member_bound(*a, "name"), 12u);
  EXPECT_EQ(member_bound(*a, "names"), 7u);
  EXPECT_EQ(member_bound(*a, "keys"), 3u);
  EXPECT_EQ(member_bound(*a, "missing"), std::nullopt);
  EXPECT_EQ(member_bound(*struct_body(idl, "B"), "name"), 5u);
}

TEST(IdlBounds, TruncatedKeepsTheFirstCharacters) {
  EXPECT_EQ(truncated("controller-with-a-long-name", 10), "controller");
  EXPECT_EQ(truncated("pd", msg::MAX_ID_LENGTH), "pd");
  EXPECT_EQ(truncated(std::string(300, 'x'), msg::MAX_TEXT_LENGTH).size(), msg::MAX_TEXT_LENGTH);
}

}  // namespace
}  // namespace maglev::supervisor
