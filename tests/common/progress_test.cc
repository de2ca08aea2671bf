#include "colonsim/common/progress.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace colonsim {
namespace {

TEST(FormatEtaTest, MinutesUnderAnHourHoursFromOne) {
  EXPECT_EQ(FormatEta(0), "0m00s");
  EXPECT_EQ(FormatEta(59.6), "1m00s");
  EXPECT_EQ(FormatEta(725), "12m05s");
  EXPECT_EQ(FormatEta(3599), "59m59s");
  EXPECT_EQ(FormatEta(3600), "1h00m");
  EXPECT_EQ(FormatEta(3 * 3600 + 7 * 60 + 30), "3h07m");
  EXPECT_EQ(FormatEta(250 * 3600), "250h00m");
  EXPECT_EQ(FormatEta(NAN), "?");
  EXPECT_EQ(FormatEta(INFINITY), "?");
  EXPECT_EQ(FormatEta(-1), "?");
  EXPECT_EQ(FormatEta(1e9), "?");
}

// what the status line wrote to a memory stream
class StatusLineTest : public ::testing::Test {
 protected:
  void SetUp() override { out_ = open_memstream(&buf_, &size_); }
  void TearDown() override { std::free(buf_); }
  std::string Written() {
    std::fclose(out_);
    return std::string(buf_, size_);
  }
  char* buf_ = nullptr;
  size_t size_ = 0;
  std::FILE* out_ = nullptr;
};

TEST_F(StatusLineTest, ATerminalGetsOneLineRewrittenInPlace) {
  StatusLine s(out_, true, 1.0, 30.0);
  EXPECT_TRUE(s.Due(0));
  s.Print(0, "a");
  EXPECT_FALSE(s.Due(0.5));
  EXPECT_TRUE(s.Due(1.0));
  s.Print(1.0, "b");
  s.Finish();
  EXPECT_EQ(Written(), "\ra   \rb   \n");
}

TEST_F(StatusLineTest, ALogGetsFullLinesAtItsLongerInterval) {
  StatusLine s(out_, false, 1.0, 30.0);
  s.Print(0, "a");
  EXPECT_FALSE(s.Due(29));
  EXPECT_TRUE(s.Due(30));
  s.Print(30, "b");
  s.Finish();
  EXPECT_EQ(Written(), "a\nb\n");
}

TEST_F(StatusLineTest, NothingPrintedNothingToFinish) {
  StatusLine s(out_, true, 1.0, 30.0);
  s.Finish();
  EXPECT_EQ(Written(), "");
}

}  // namespace
}  // namespace colonsim
