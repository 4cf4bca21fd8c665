// Runs the bad-config corpus tests/data/bad/: each YAML file is a copy of the shipped config with
// one mistake; tests/data/bad/expected.txt gives, per file, a fragment the error must contain.
// Oracle: the fragments were written by hand from the mistake (what a user should be told), not
// produced by the loader. Tests run from the source root (lincov_add_test's WORKING_DIRECTORY).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

#include "lincov/lunar_return/config_loader.h"

namespace lincov {
namespace {

const char* const kCorpusDir = "tests/data/bad";
// Issue 7: "at least 30, one mistake each".
constexpr std::size_t kMinCorpusSize = 30;

std::map<std::string, std::string> ReadExpected() {
  std::map<std::string, std::string> expected;
  std::ifstream in(std::string(kCorpusDir) + "/expected.txt");
  EXPECT_TRUE(in.good()) << "cannot read expected.txt";
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t tab = line.find('\t');
    EXPECT_NE(tab, std::string::npos) << "line without TAB: " << line;
    if (tab == std::string::npos) continue;
    const bool inserted = expected.emplace(line.substr(0, tab), line.substr(tab + 1)).second;
    EXPECT_TRUE(inserted) << "file listed twice: " << line.substr(0, tab);
  }
  return expected;
}

TEST(BadConfigs, EveryFileIsListedAndEveryListedFileExists) {
  const auto expected = ReadExpected();
  std::set<std::string> on_disk;
  for (const auto& entry : std::filesystem::directory_iterator(kCorpusDir)) {
    if (entry.path().extension() == ".yaml") on_disk.insert(entry.path().filename().string());
  }
  for (const auto& name : on_disk) EXPECT_EQ(expected.count(name), 1u) << name << " not listed";
  for (const auto& [name, fragment] : expected) {
    EXPECT_EQ(on_disk.count(name), 1u) << name << " listed but missing";
  }
  EXPECT_GE(on_disk.size(), kMinCorpusSize);
}

TEST(BadConfigs, EachIsRefusedWithPositionAndExpectedMessage) {
  const auto expected = ReadExpected();
  ASSERT_GE(expected.size(), kMinCorpusSize);
  for (const auto& [name, fragment] : expected) {
    const std::string path = std::string(kCorpusDir) + "/" + name;
    SCOPED_TRACE(path);
    std::string message;
    try {
      (void)LoadScenarioConfig(path);
      ADD_FAILURE() << "loaded without error";
      continue;
    } catch (const ConfigError& e) {
      message = e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "threw a non-ConfigError: " << e.what();
      continue;
    }
    EXPECT_NE(message.find(fragment), std::string::npos)
        << "message: " << message << "\nexpected fragment: " << fragment;
    // FILE:LINE:COLUMN: with 1-based numbers, then text; one line.
    const std::regex prefix("^" + std::regex_replace(path, std::regex(R"([.])"), R"(\.)") +
                            R"(:[1-9][0-9]*:[1-9][0-9]*: \S)");
    EXPECT_TRUE(std::regex_search(message, prefix)) << "message: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "message: " << message;
  }
}

}  // namespace
}  // namespace lincov
