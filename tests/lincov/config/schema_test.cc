// Tests of the schema readers (lincov/config/schema.h): each reader's "expected X, found Y"
// text, duplicate and unknown keys, ranges with units, the UTF-8 and control-character rules.
// The oracle is the lunar-return dialect that tests/data/bad/expected.txt pins.
#include "lincov/config/schema.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace lincov::config {
namespace {

const KeyTable& Keys() {
  static const KeyTable keys = {{"", {"scenario", "name", "sec", "list", "matrix"}},
                                {"sec", {"count", "flag", "kind", "length_km", "angle_deg"}}};
  return keys;
}

/// The message of the ConfigError that read(c, top) throws for `text`, or "no error".
std::string Message(const std::string& text,
                    const std::function<void(const Context&, const Section&)>& read) {
  try {
    LoadConfigText(text, "s.yaml", {}, Keys(), [&](const Context& c, const YAML::Node& root) {
      read(c, Root(c, root));
      return 0;
    });
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

void ReadSec(const Context& c, const Section& top) {
  bool present = false;
  const Section sec = SubSection(c, top, "sec", true, &present);
  int count = 0;
  ReadInteger(c, sec, "count", 1, 10, false, &count);
  bool flag = false;
  ReadBool(c, sec, "flag", false, &flag);
  std::string kind;
  ReadChoice(c, sec, "kind", {"earth", "moon"}, "a body, one of", false, &kind);
  double x = 0.0;
  ReadNumber(c, sec, "length_km", Positive("km"), false, &x);
  ReadNumber(c, sec, "angle_deg", Between(0.0, false, 90.0, true, "deg", "a right angle"), false,
             &x);
}

TEST(Schema, DuplicateKeyIsRefusedWithBothLocations) {
  EXPECT_EQ(Message("sec:\n  count: 1\n  flag: true\n  count: 2\n", ReadSec),
            "s.yaml:4:3: sec.count: expected each key once, found duplicate key 'count' (first "
            "at line 2)");
  EXPECT_EQ(Message("sec: {}\nsec: {}\n", ReadSec),
            "s.yaml:2:1: sec: expected each key once, found duplicate key 'sec' (first at line "
            "1)");
}

TEST(Schema, UnknownKeyGetsDidYouMean) {
  EXPECT_EQ(Message("sec:\n  cuont: 1\n", ReadSec),
            "s.yaml:2:3: sec.cuont: unknown key 'cuont' (did you mean 'count'?)");
  EXPECT_EQ(Message("sec: {}\nsce: 1\n", ReadSec),
            "s.yaml:2:1: sce: unknown key 'sce' (did you mean 'sec'?)");
}

TEST(Schema, MissingRequiredKeyPointsAtItsParent) {
  EXPECT_EQ(Message("name: x\n", ReadSec),
            "s.yaml:1:1: sec: expected required key 'sec' at the top level, found it missing");
}

TEST(Schema, NumbersMeetTheirRangeWithUnit) {
  EXPECT_EQ(Message("sec: {length_km: 0}\n", ReadSec),
            "s.yaml:1:18: sec.length_km: expected a number > 0 km, found 0 km");
  EXPECT_EQ(Message("sec: {angle_deg: 90}\n", ReadSec),
            "s.yaml:1:18: sec.angle_deg: expected a number in [0, 90) deg (a right angle), found "
            "90 deg");
  EXPECT_EQ(Message("sec: {length_km: \"3\"}\n", ReadSec),
            "s.yaml:1:18: sec.length_km: expected a number > 0 km, found string '3'");
  EXPECT_EQ(Message("sec: {length_km: .inf}\n", ReadSec),
            "s.yaml:1:18: sec.length_km: expected a number > 0 km, found '.inf'");
  EXPECT_EQ(Message("sec: {length_km: 2.5}\n", ReadSec), "no error");
}

TEST(Schema, IntegersBoolsAndEnums) {
  EXPECT_EQ(Message("sec: {count: 2.5}\n", ReadSec),
            "s.yaml:1:14: sec.count: expected an integer in [1, 10], found '2.5'");
  EXPECT_EQ(Message("sec: {count: 11}\n", ReadSec),
            "s.yaml:1:14: sec.count: expected an integer in [1, 10], found 11");
  EXPECT_EQ(Message("sec: {flag: yes}\n", ReadSec),
            "s.yaml:1:13: sec.flag: expected true or false, found 'yes'");
  EXPECT_EQ(Message("sec: {kind: mooon}\n", ReadSec),
            "s.yaml:1:13: sec.kind: expected a body, one of earth|moon, found 'mooon' (did you "
            "mean 'moon'?)");
  EXPECT_EQ(Message("sec: {kind: }\n", ReadSec),
            "s.yaml:1:13: sec.kind: expected a body, one of earth|moon, found nothing (null)");
}

TEST(Schema, StringsAreUtf8AndMessagesStayOnOneLine) {
  const auto read_name = [](const Context& c, const Section& top) {
    std::string name;
    ReadString(c, top, "name", "a name string", false, &name);
  };
  EXPECT_EQ(Message("name: \"caf\xC3\xA9\"\n", read_name), "no error");
  EXPECT_EQ(Message("name: \"caf\xE9\"\n", read_name),
            "s.yaml:1:7: name: expected a name string in UTF-8, found bytes that are not UTF-8");
  EXPECT_EQ(Message("name: [1]\n", read_name),
            "s.yaml:1:7: name: expected a name string, found a list of 1 entry");
  // A control character in a key (escaped in a quoted key) does not break the line.
  const std::string m = Message("\"na\\nme\": 1\n", read_name);
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_EQ(m.rfind("s.yaml:1:1: na me: unknown key 'na?me'", 0), 0u) << m;
}

TEST(Schema, ListsAndMatrices) {
  const auto read_list = [](const Context& c, const Section& top) {
    (void)NumberList(c, Child(c, top, "list", true), "list", top.mark, NonNegative("m"), "x, y, z",
                     3);
  };
  EXPECT_EQ(Message("list: [1, 2, 3]\n", read_list), "no error");
  EXPECT_EQ(Message("list: [1, 2]\n", read_list),
            "s.yaml:1:7: list: expected a list of 3 numbers (x, y, z), found a list of 2 entries");
  EXPECT_EQ(Message("list: [1, -2, 3]\n", read_list),
            "s.yaml:1:11: list[1]: expected a number >= 0 m, found -2 m");
  Eigen::MatrixXd m;
  const auto read_matrix = [&m](const Context& c, const Section& top) {
    m = UpperTriangleMatrix(c, Child(c, top, "matrix", true), "matrix", top.mark, 2);
  };
  EXPECT_EQ(Message("matrix: [[1, 2], [3]]\n", read_matrix), "no error");
  EXPECT_EQ(m(0, 1), 2.0);
  EXPECT_EQ(m(1, 0), 2.0);  // symmetric
  EXPECT_EQ(m(1, 1), 3.0);
  EXPECT_EQ(Message("matrix: [[1, 2], [3, 4]]\n", read_matrix),
            "s.yaml:1:18: matrix[1]: expected a row of 1 numbers (row 1 from the diagonal), found "
            "2 numbers");
}

}  // namespace
}  // namespace lincov::config
