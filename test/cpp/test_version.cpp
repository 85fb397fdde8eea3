#include <gtest/gtest.h>

#include <string>

#include "orchard_plugins/version.h"

TEST(Version, IsSemantic) {
  const std::string v = orchard_plugins::version();
  EXPECT_EQ(v, "0.1.0");
}
