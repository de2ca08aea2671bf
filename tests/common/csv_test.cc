#include "colonsim/common/csv.h"

#include <gtest/gtest.h>

#include <cmath>

#include "colonsim/common/error.h"
#include "error_of.h"

namespace colonsim {
namespace {

using test::ErrorOf;

CsvFile Parse(const std::string& text) { return CsvFile::Parse(text, "run/t.csv", "trajectory", "re-run eval"); }

TEST(CsvTest, ReadsHeaderAndRowsSkippingBlankLinesAndCarriageReturns) {
  const CsvFile f = Parse("name,arc_mm\r\nrectum,0.0\r\n\ncaecum,+1250\n");
  EXPECT_EQ(f.header(), (std::vector<std::string>{"name", "arc_mm"}));
  ASSERT_EQ(f.num_rows(), 2u);
  EXPECT_EQ(f.Text(1, f.Column("name")), "caecum");
  EXPECT_EQ(f.Double(1, f.Column("arc_mm")), 1250.0);
  EXPECT_EQ(f.FindColumn("x_mm"), -1);
}

TEST(CsvTest, AnEmptyLastFieldIsAField) {
  const CsvFile f = Parse("a,b\n1,\n");
  EXPECT_EQ(f.Text(0, 1), "");
  EXPECT_NE(ErrorOf([&] { f.Double(0, 1); }).find("'' is not a number"), std::string::npos);
}

TEST(CsvTest, ABadNumberNamesFileRowAndColumnAndEndsWithTheHint) {
  const CsvFile f = Parse("steps,x_mm\n1,2\n2,3.5x\n");
  EXPECT_EQ(f.Int(0, 0), 1);
  const std::string what = ErrorOf([&] { f.Double(1, f.Column("x_mm")); });
  EXPECT_EQ(what, "trajectory run/t.csv: row 3, column 'x_mm': '3.5x' is not a number; hint: re-run eval");
  EXPECT_NE(ErrorOf([&] { Parse("n\n1.5\n").Int(0, 0); }).find("row 2, column 'n': '1.5' is not an integer"),
            std::string::npos);
}

TEST(CsvTest, RefusesAMissingColumnARaggedRowAndAnEmptyFile) {
  EXPECT_NE(ErrorOf([&] { Parse("a,b\n1,2\n").Column("c"); }).find("no column 'c'"), std::string::npos);
  const std::string ragged = ErrorOf([&] { Parse("a,b\n1,2\n\n3\n"); });
  EXPECT_NE(ragged.find("run/t.csv: row 4 has 1 fields, the header 2"), std::string::npos) << ragged;
  EXPECT_NE(ErrorOf([&] { Parse("\n\n"); }).find("empty"), std::string::npos);
}

TEST(CsvTest, AMissingFileNamesItAndTheHint) {
  const std::string what = ErrorOf([] { CsvFile::Read("/no/such.csv", "landmarks", "delete it"); });
  EXPECT_NE(what.find("landmarks /no/such.csv"), std::string::npos) << what;
  EXPECT_NE(what.find("delete it"), std::string::npos) << what;
}

TEST(CsvTest, CallersChecksNameTheFieldToo) {
  const CsvFile f = Parse("x_mm\nnan\n");
  EXPECT_TRUE(std::isnan(f.Double(0, 0)));
  EXPECT_EQ(ErrorOf([&] { f.Fail(0, 0, "is not finite"); }),
            "trajectory run/t.csv: row 2, column 'x_mm': is not finite; hint: re-run eval");
}

TEST(ParseNumberTest, TakesOnlyAWholeNumber) {
  double v = 0;
  EXPECT_TRUE(ParseDouble("-1.5e3", &v));
  EXPECT_EQ(v, -1500);
  EXPECT_TRUE(ParseDouble("+2.5e1", &v));
  EXPECT_EQ(v, 25);
  EXPECT_TRUE(ParseDouble("inf", &v));
  EXPECT_TRUE(std::isinf(v));
  EXPECT_TRUE(ParseDouble("nan", &v));
  for (const char* bad : {"", "2.5x", " 2", "2 ", "+", "+-1", "1,5", "0x10"}) EXPECT_FALSE(ParseDouble(bad, &v)) << bad;
  int64_t i = 0;
  EXPECT_TRUE(ParseInt64("1000000000192", &i));
  EXPECT_EQ(i, 1000000000192);
  EXPECT_TRUE(ParseInt64("-7", &i));
  EXPECT_EQ(i, -7);
  for (const char* bad : {"", "1.0", "1e3", "12a", "99999999999999999999"}) EXPECT_FALSE(ParseInt64(bad, &i)) << bad;
}

}  // namespace
}  // namespace colonsim
