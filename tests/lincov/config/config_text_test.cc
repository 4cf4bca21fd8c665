// Tests of the config toolkit's text helpers (lincov/config/config_text.h): the edit distance
// behind "did you mean", the UTF-8 rule, quoting that keeps a message on one line, and how
// nodes are described. Oracles: hand-counted edit distances and RFC 3629's examples.
#include "lincov/config/config_text.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace lincov::config {
namespace {

TEST(ConfigText, EditDistanceCountsATranspositionAsOneEdit) {
  // Optimal string alignment: "k_sgima" -> "k_sigma" is one swap (Levenshtein would say 2).
  EXPECT_EQ(EditDistance("k_sgima", "k_sigma"), 1u);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("", "abc"), 3u);
  EXPECT_EQ(EditDistance("same", "same"), 0u);
}

TEST(ConfigText, NearestSuggestsOnlyPlausibleMisspellings) {
  const std::vector<std::string> keys = {"start_h", "step_h", "count", "body"};
  EXPECT_EQ(Nearest("stpe_h", keys), "step_h");
  EXPECT_EQ(Nearest("cuont", keys), "count");
  // Far from every key (distance > max(2, length / 3)): no suggestion.
  EXPECT_EQ(Nearest("completely_different", keys), "");
  EXPECT_EQ(UnknownKeyText("cuont", keys), "unknown key 'cuont' (did you mean 'count'?)");
  EXPECT_EQ(UnknownKeyText("zzzzzzzzzz", keys),
            "unknown key 'zzzzzzzzzz' (valid keys: start_h, step_h, count, body)");
}

TEST(ConfigText, Utf8RuleRefusesMalformedSequences) {
  EXPECT_TRUE(IsUtf8("plain ascii"));
  EXPECT_TRUE(IsUtf8("Lun\xC3\xA4r \xE2\x82\xAC \xF0\x9F\x9A\x80"));  // ä, €, rocket
  EXPECT_FALSE(IsUtf8("\xC3"));                                       // truncated
  EXPECT_FALSE(IsUtf8("\xC0\xAF"));                                   // overlong '/'
  EXPECT_FALSE(IsUtf8("\xED\xA0\x80"));                               // surrogate U+D800
  EXPECT_FALSE(IsUtf8("\xF4\x90\x80\x80"));                           // above U+10FFFF
  EXPECT_FALSE(IsUtf8("\xFF"));
}

TEST(ConfigText, QuoteKeepsOneLineAndCutsLongText) {
  EXPECT_EQ(Quote("a\nb\x1b"
                  "c\x7f"),
            "'a?b?c?'");
  const std::string quoted = Quote(std::string(100, 'x'));
  EXPECT_EQ(quoted.size(), kMaxQuotedChars + 2);  // the two quotes
  EXPECT_EQ(quoted.substr(quoted.size() - 4), "...'");
}

TEST(ConfigText, PathsAndPatterns) {
  EXPECT_EQ(Join("", "a"), "a");
  EXPECT_EQ(Join("a", "b"), "a.b");
  EXPECT_EQ(Indexed("a", 2), "a[2]");
  EXPECT_EQ(PatternOf("cases[12].id"), "cases[].id");
  EXPECT_EQ(PatternOf("m[1][0]"), "m[][]");
  EXPECT_TRUE(IsPathPrefix("a.b", "a.b"));
  EXPECT_TRUE(IsPathPrefix("a.b", "a.b.c"));
  EXPECT_TRUE(IsPathPrefix("a.b", "a.b[2]"));
  EXPECT_FALSE(IsPathPrefix("a.b", "a.bc"));
}

TEST(ConfigText, DescribeSaysWhatANodeIs) {
  EXPECT_EQ(Describe(YAML::Load("~")), "nothing (null)");
  EXPECT_EQ(Describe(YAML::Node()), "nothing (null)");
  EXPECT_EQ(Describe(YAML::Load("3")), "'3'");
  EXPECT_EQ(Describe(YAML::Load("\"3\"")), "string '3'");
  EXPECT_EQ(Describe(YAML::Load("[1]")), "a list of 1 entry");
  EXPECT_EQ(Describe(YAML::Load("[1, 2]")), "a list of 2 entries");
  EXPECT_EQ(Describe(YAML::Load("{a: 1}")), "a mapping");
}

}  // namespace
}  // namespace lincov::config
