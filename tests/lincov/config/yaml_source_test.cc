// Tests of where a config's YAML comes from (lincov/config/yaml_source.h): located syntax
// errors, override paths and values, and that an error on an overridden value names `--set KEY`.
#include "lincov/config/yaml_source.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lincov/config/schema.h"

namespace lincov::config {
namespace {

const KeyTable& Keys() {
  static const KeyTable keys = {
      {"", {"scenario", "sec", "items"}}, {"sec", {"x", "y"}}, {"items[]", {"v"}}};
  return keys;
}

struct Toy {
  double x{1.0};
  double y{2.0};
  std::vector<double> v;
};

Toy Load(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return LoadConfigText(text, "toy.yaml", overrides, Keys(),
                        [](const Context& c, const YAML::Node& root) {
                          const Section top = Root(c, root);
                          Toy t;
                          bool present = false;
                          const Section sec = SubSection(c, top, "sec", false, &present);
                          if (present) {
                            ReadNumber(c, sec, "x", Positive("km"), false, &t.x);
                            ReadNumber(c, sec, "y", Positive("km"), false, &t.y);
                          }
                          const YAML::Node items = Child(c, top, "items", false);
                          if (items.IsDefined()) {
                            const auto list = List(c, items, "items", top.mark, "items", false);
                            for (std::size_t i = 0; i < list.size(); ++i) {
                              const Section item = ListItem(c, list[i], Indexed("items", i));
                              double v = 0.0;
                              ReadNumber(c, item, "v", NonNegative(""), true, &v);
                              t.v.push_back(v);
                            }
                          }
                          return t;
                        });
}

std::string Message(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    (void)Load(text, overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(YamlSource, SyntaxErrorsAreLocated) {
  EXPECT_EQ(Message("sec: [1, 2\n").rfind("toy.yaml:", 0), 0u);
  EXPECT_NE(Message("sec: [1, 2\n").find("YAML syntax error"), std::string::npos);
}

TEST(YamlSource, OverridesWriteIntoTheTreeAndCreateAbsentSections) {
  const Toy t = Load("scenario: toy\nitems:\n  - {v: 1}\n  - {v: 2}\n",
                     {"sec.x=5", "items[1].v=7", "sec.x=6"});
  EXPECT_EQ(t.x, 6.0);  // the later override wins
  EXPECT_EQ(t.y, 2.0);  // untouched key keeps its default
  EXPECT_EQ(t.v, (std::vector<double>{1.0, 7.0}));
}

TEST(YamlSource, ErrorsOnOverriddenValuesNameTheOverride) {
  EXPECT_EQ(Message("sec: {x: 1}\n", {"sec.x=-1"}),
            "--set sec.x: expected a number > 0 km, found -1 km");
  // A whole section from --set: the key below it is named after the override.
  EXPECT_EQ(Message("sec: {x: 1}\n", {"sec={x: 1, y: abc}"}),
            "--set sec: sec.y: expected a number > 0 km, found 'abc'");
  // The file's own value keeps its position.
  EXPECT_EQ(Message("sec: {x: 1, y: 0}\n", {"sec.x=2"}),
            "toy.yaml:1:16: sec.y: expected a number > 0 km, found 0 km");
}

TEST(YamlSource, BadOverridePathsAreRefusedWithDidYouMean) {
  EXPECT_EQ(Message("sec: {x: 1}\n", {"sec.z=1"}),
            "--set sec.z: unknown key 'z' (did you mean 'x'?)");
  EXPECT_EQ(Message("sec: {x: 1}\n", {"sec.x.deeper=1"}),
            "--set sec.x.deeper: expected a path to a value, found key 'deeper' below 'sec.x', "
            "which has no sub-keys");
  EXPECT_EQ(Message("items: [{v: 1}]\n", {"items[3].v=1"}),
            "--set items[3].v: expected an index below 1 ('items' has 1 entries), found [3]");
  EXPECT_EQ(Message("sec: {x: 1}\n", {"sec.x"}).rfind("--set sec.x: expected KEY=VALUE", 0), 0u);
  EXPECT_EQ(Message("sec: {x: 1}\n", {"sec..x=1"}).rfind("--set sec..x: expected a YAML path", 0),
            0u);
}

TEST(YamlSource, PathSyntax) {
  const auto p = ParseConfigPath("a.b[2][0].c");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1].key, "b");
  EXPECT_EQ(p[1].indices, (std::vector<std::size_t>{2, 0}));
  std::string why;
  EXPECT_FALSE(IsValidConfigPath("a[x]", &why));
  EXPECT_NE(why.find("expected a non-negative index"), std::string::npos);
  EXPECT_EQ(SplitOverride("a=b=c"), std::make_pair(std::string("a"), std::string("b=c")));
}

TEST(YamlSource, UnreadableFileIsAConfigError) {
  try {
    (void)ReadConfigFile("no/such/file.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("no/such/file.yaml: expected a readable YAML file", 0),
              0u);
  }
}

}  // namespace
}  // namespace lincov::config
