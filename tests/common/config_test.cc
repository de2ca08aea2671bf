#include "colonsim/common/config.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

#include "colonsim/common/error.h"
#include "error_of.h"

namespace colonsim {
namespace {

using test::ErrorOf;

TEST(ConfigTest, Int64ReadsExactIntegers) {
  const Config c = Config::LoadString("big: 9007199254740993\nneg: -5\n", "t.yaml");
  // 2^53 + 1: a double would round it to 2^53
  EXPECT_EQ(c.GetInt64("big", 0, 0, std::numeric_limits<int64_t>::max()), 9007199254740993);
  EXPECT_EQ(c.GetInt64("neg", 0, -10, 10), -5);
  EXPECT_EQ(c.GetInt64("absent", 42, 0, 100), 42);
  c.CheckAllUsed();
}

TEST(ConfigTest, Uint64ReadsTheWholeRange) {
  const Config c = Config::LoadString("seed: 18446744073709551615\n", "t.yaml");
  EXPECT_EQ(c.GetUint64("seed", 0, 0, std::numeric_limits<uint64_t>::max()),
            std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(c.GetUint64("absent", 7, 0, 10), 7u);
}

TEST(ConfigTest, Int64RefusesFractionsExponentsAndRangeNamingFileAndKey) {
  for (const std::string v : {"1.5", "1e6", "1.5e6", "ten", "[1]"}) {
    SCOPED_TRACE(v);
    const Config c = Config::LoadString("steps: " + v + "\n", "run.yaml");
    const std::string what = ErrorOf([&] { c.GetInt64("steps", 0, 0, 100); });
    EXPECT_NE(what.find("run.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("'steps' must be an integer"), std::string::npos) << what;
  }
  const Config c = Config::LoadString("steps: 101\n", "run.yaml");
  EXPECT_NE(ErrorOf([&] { c.GetInt64("steps", 0, 0, 100); }).find("out of range"), std::string::npos);
}

TEST(ConfigTest, Uint64RefusesNegativesAndFractions) {
  for (const std::string v : {"-1", "2.5", "1e3"}) {
    SCOPED_TRACE(v);
    const Config c = Config::LoadString("seed: " + v + "\n", "run.yaml");
    const std::string what = ErrorOf([&] { c.GetUint64("seed", 0, 0, 100); });
    EXPECT_NE(what.find("run.yaml: key 'seed' must be a non-negative integer"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace colonsim
