// version: the library reports the one version of the project (CMake's project VERSION, which
// the tests' build passes in as UOS_PROJECT_VERSION), as MAJOR.MINOR.PATCH.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "uos/core/version.h"

namespace uos {
namespace {

TEST(Version, IsTheProjectVersionAsMajorMinorPatch) {
    const std::string v = version();
    EXPECT_EQ(v, UOS_PROJECT_VERSION);
    EXPECT_TRUE(std::regex_match(v, std::regex(R"(\d+\.\d+\.\d+)"))) << v;
}

}  // namespace
}  // namespace uos
