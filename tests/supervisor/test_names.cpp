// The names of requests, as `supervisor ctl` and the dashboard's gateway take them: every
// REQUEST_* has one, and the name leads back to it.
#include <gtest/gtest.h>

#include "supervisor/names.h"
#include "transport/wire_types.h"

namespace maglev::supervisor {
namespace {

TEST(Names, EveryRequestNameLeadsBackToItsRequest) {
  for (std::uint32_t action = msg::REQUEST_ARM; action <= msg::REQUEST_NOTE; ++action) {
    const std::string name = request_name(action);
    EXPECT_EQ(name.find("unknown"), std::string::npos) << action;
    EXPECT_EQ(request_from_name(name), action) << name;
  }
  EXPECT_EQ(request_from_name("start-recording"), msg::REQUEST_START_RECORDING);
  EXPECT_EQ(request_from_name("launch"), std::nullopt);
  EXPECT_EQ(request_from_name("unknown(99)"), std::nullopt);
  EXPECT_EQ(request_from_name(""), std::nullopt);
}

}  // namespace
}  // namespace maglev::supervisor
