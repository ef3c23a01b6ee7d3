#include "io/text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <locale>
#include <random>

#include "core/error.h"
#include "support/shared_data.h"

namespace matchloc::io {
namespace {

using Fields = std::vector<std::string_view>;

// The InputError message of parsing `token`; empty when it parses.
std::string parse_error(const std::string& token) {
  try {
    parse_number(token, "poses.txt", "line 7: ");
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

std::uint64_t bits_of(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

TEST(TextParseNumber, ReadsSignedDecimalAndExponentForms) {
  EXPECT_EQ(parse_number("1.5", "", ""), 1.5);
  EXPECT_EQ(parse_number("+2", "", ""), 2.0);
  EXPECT_EQ(parse_number("-0.25", "", ""), -0.25);
  EXPECT_EQ(parse_number("7.0e+02", "", ""), 700.0);
  EXPECT_EQ(parse_number("1311868164.363181", "", ""), 1311868164.363181);
  EXPECT_TRUE(std::signbit(parse_number("-0", "", "")));
}

TEST(TextParseNumber, RejectsNanAndInfinityAsNotFinite) {
  for (const char* token : {"nan", "NaN", "-nan", "inf", "-inf", "+inf", "Infinity"}) {
    EXPECT_EQ(parse_error(token),
              std::string("poses.txt: line 7: '") + token + "' is not a finite number");
  }
}

TEST(TextParseNumber, RejectsOverflowAsOutOfRange) {
  for (const char* token : {"1e999", "-1e999"}) {
    EXPECT_EQ(parse_error(token),
              std::string("poses.txt: line 7: '") + token + "' is out of the range of a double");
  }
}

TEST(TextParseNumber, RejectsAnythingButOneWholeNumber) {
  for (const char* token :
       {"", " 1", "1 ", "1,5", "1.5.3", "1.5s", "0x10", "1e", "+", "-", "++1", "+-1", "abc"}) {
    EXPECT_EQ(parse_error(token),
              std::string("poses.txt: line 7: '") + token + "' is not a number");
  }
}

// A locale that writes and reads numbers the German way: 1.234,5.
struct CommaDecimal : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};

TEST(TextParseNumber, AndFormatNumberIgnoreTheGlobalLocale) {
  const std::locale previous =
      std::locale::global(std::locale(std::locale::classic(), new CommaDecimal));
  const double parsed = parse_number("1234.5", "", "");
  const std::string formatted = format_number(1234.5);
  std::locale::global(previous);
  EXPECT_EQ(parsed, 1234.5);
  EXPECT_EQ(formatted, "1234.5");
}

TEST(TextFormatNumber, WritesTheShortestFormThatReadsBack) {
  EXPECT_EQ(format_number(1.0), "1");
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(format_number(1311868164.363181), "1311868164.363181");
  EXPECT_EQ(format_number(-0.0), "-0");
  EXPECT_EQ(format_number(1e21), "1e+21");
}

TEST(TextFormatNumber, RoundTripsEveryFiniteDoubleBitIdentically) {
  std::mt19937_64 rng(11);
  std::vector<double> values = {
      std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
      std::numeric_limits<double>::min(), -std::numeric_limits<double>::denorm_min(), -0.0};
  while (values.size() < 20000) {
    const std::uint64_t bits = rng();
    double value = 0;
    std::memcpy(&value, &bits, sizeof value);
    if (std::isfinite(value)) values.push_back(value);
  }
  for (double value : values) {
    const std::string text = format_number(value);
    ASSERT_EQ(bits_of(parse_number(text, "", "")), bits_of(value)) << text;
  }
}

TEST(TextSplit, KeepsEmptyFieldsAndTrimsEach) {
  EXPECT_EQ(split("a,,b", ','), (Fields{"a", "", "b"}));
  EXPECT_EQ(split(" a ,\tb ,", ','), (Fields{"a", "b", ""}));
  EXPECT_EQ(split("", ','), (Fields{""}));
  EXPECT_EQ(split("x", ','), (Fields{"x"}));
}

TEST(TextSplit, WhitespaceSplitsOnRunsOfBlanks) {
  EXPECT_EQ(split_whitespace(" 1\t2   3 \r"), (Fields{"1", "2", "3"}));
  EXPECT_TRUE(split_whitespace(" \t ").empty());
  EXPECT_EQ(trim(" \t x y \r"), "x y");
  EXPECT_EQ(trim("   "), "");
}

TEST(TextReadContentLines, SkipsCommentsBlanksAndTheByteOrderMarkAndKeepsLineNumbers) {
  const auto file = testing::temp_dir("io-text-lines") / "poses.txt";
  std::ofstream(file) << "\xEF\xBB\xBF# comment\n\n  1 2 \r\n\t# indented\nlast";
  const std::vector<TextLine> lines = read_content_lines(file.string());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].number, 3u);
  EXPECT_EQ(lines[0].text, "1 2");
  EXPECT_EQ(lines[1].number, 5u);
  EXPECT_EQ(lines[1].text, "last");

  std::ofstream(file) << "\xEF\xBB\xBF"
                      << "filename,timestamp\r\n";
  EXPECT_EQ(read_content_lines(file.string()).at(0).text, "filename,timestamp");
  EXPECT_THROW(read_content_lines((file.parent_path() / "absent.txt").string()), InputError);
}

TEST(TextCsv, MatchesColumnsIgnoringCaseAndChecksFieldCounts) {
  const auto file = testing::temp_dir("io-text-csv") / "frames.csv";
  std::ofstream(file) << "FileName, Timestamp\n# comment\na.png,1\n";
  const Csv csv = read_csv(file.string());
  EXPECT_EQ(csv.require_column("filename"), 0u);
  EXPECT_EQ(csv.column("TIMESTAMP"), 1u);
  EXPECT_FALSE(csv.column("Easting").has_value());
  ASSERT_EQ(csv.rows.size(), 1u);
  EXPECT_EQ(csv.rows[0].number, 3u);
  EXPECT_EQ(csv.fields[0], (std::vector<std::string>{"a.png", "1"}));

  std::ofstream(file) << "filename,timestamp\na.png,1\nb.png,2,3\n";
  try {
    read_csv(file.string());
    ADD_FAILURE() << "a row with three fields was accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()), file.string() + ":3: expected 2 fields, found 3");
  }
}

}  // namespace
}  // namespace matchloc::io
