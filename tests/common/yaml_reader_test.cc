#include "common/yaml_reader.h"

#include <cstdint>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/thrown_message.h"

namespace burrow::common {
namespace {

using ::burrow::test_support::ThrownMessage;

std::string ErrorOf(const std::function<void()>& f) { return ThrownMessage<ConfigError>(f); }

YamlReader Parse(const std::string& text) { return YamlReader::FromString(text, "t.yaml"); }

TEST(YamlReaderTest, RequiredScalarConverts) {
  const YamlReader r = Parse("a: 3\nb: 1.5\nc: yes\nd: text\ne: -7\nf: 4000000000\ng: 0.25\n");
  EXPECT_EQ(r.Get<int>("a"), 3);
  EXPECT_DOUBLE_EQ(r.Get<double>("b"), 1.5);
  EXPECT_TRUE(r.Get<bool>("c"));
  EXPECT_EQ(r.Get<std::string>("d"), "text");
  EXPECT_EQ(r.Get<int64_t>("e"), -7);
  EXPECT_EQ(r.Get<uint32_t>("f"), 4000000000u);
  EXPECT_FLOAT_EQ(r.Get<float>("g"), 0.25f);
}

TEST(YamlReaderTest, ErrorsNameFileAndKeyPath) {
  const YamlReader r = Parse("outer:\n  inner: 2.5\n");
  EXPECT_EQ(ErrorOf([&] { r.Child("outer").Get<int>("inner"); }),
            "t.yaml: outer.inner: expected an integer, got '2.5'");
}

TEST(YamlReaderTest, MissingRequiredKeyIsAnError) {
  const YamlReader r = Parse("outer:\n  a: 1\n");
  EXPECT_EQ(ErrorOf([&] { r.Child("outer").Get<int>("b"); }), "t.yaml: outer.b: required key is missing");
}

TEST(YamlReaderTest, OptionalKeyFallsBackOnlyWhenAbsent) {
  const YamlReader r = Parse("present: 5\nwrong: abc\n");
  EXPECT_EQ(r.Get<int>("absent", 9), 9);
  EXPECT_EQ(r.Get<int>("present", 9), 5);
  EXPECT_EQ(ErrorOf([&] { r.Get<int>("wrong", 9); }), "t.yaml: wrong: expected an integer, got 'abc'");
}

TEST(YamlReaderTest, IntegersAreStrict) {
  const YamlReader r = Parse("frac: 1.5\nbig: 300000000000\nneg: -1\ndec: 010\nhex: 0x1F\nbadhex: 0xZZ\n");
  EXPECT_NE(ErrorOf([&] { r.Get<int>("frac"); }).find("t.yaml: frac: expected an integer"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([&] { r.Get<int>("big"); }),
            "t.yaml: big: value 300000000000 does not fit the field's integer type");
  EXPECT_EQ(ErrorOf([&] { r.Get<uint32_t>("neg"); }),
            "t.yaml: neg: value -1 does not fit the field's integer type");
  // YAML 1.2: a leading zero does not make a number octal.
  EXPECT_EQ(r.Get<int>("dec"), 10);
  EXPECT_EQ(r.Get<int>("hex"), 31);
  EXPECT_NE(ErrorOf([&] { r.Get<int>("badhex"); }).find("t.yaml: badhex: expected an integer"),
            std::string::npos);
}

TEST(YamlReaderTest, WrongTypesNameWhatWasFound) {
  const YamlReader r = Parse("list: [1, 2]\nmap: {a: 1}\nnull_value:\nword: maybe\nnan: .nan\n");
  EXPECT_EQ(ErrorOf([&] { r.Get<double>("list"); }), "t.yaml: list: expected a number, got a list");
  EXPECT_EQ(ErrorOf([&] { r.Get<std::string>("map"); }), "t.yaml: map: expected a string, got a mapping");
  EXPECT_EQ(ErrorOf([&] { r.Get<int>("null_value"); }),
            "t.yaml: null_value: expected an integer, got nothing");
  EXPECT_EQ(ErrorOf([&] { r.Get<bool>("word"); }), "t.yaml: word: expected true or false, got 'maybe'");
  EXPECT_EQ(ErrorOf([&] { r.Get<double>("nan"); }), "t.yaml: nan: expected a finite number, got '.nan'");
}

TEST(YamlReaderTest, RangeIsChecked) {
  const YamlReader r = Parse("rate: 50\nlow: -3\n");
  EXPECT_EQ(r.GetInRange<int>("rate", 1, 1000), 50);
  EXPECT_EQ(ErrorOf([&] { r.GetInRange<int>("low", 0, 10); }),
            "t.yaml: low: value -3 is out of range [0, 10]");
  EXPECT_DOUBLE_EQ(r.GetInRange<double>("absent", 0.0, 1.0, 0.5), 0.5);
  EXPECT_EQ(ErrorOf([&] { r.GetInRange<double>("low", 0.0, 1.0, 0.5); }),
            "t.yaml: low: value -3 is out of range [0, 1]");
  EXPECT_EQ(ErrorOf([&] { r.GetInRange<int>("absent", 0, 10); }), "t.yaml: absent: required key is missing");
}

TEST(YamlReaderTest, ListsAreTypedAndSized) {
  const YamlReader r = Parse("gains: [1.0, 2.5, 3]\nmixed: [1, x]\nscalar: 4\n");
  EXPECT_EQ(r.GetList<double>("gains"), (std::vector<double>{1.0, 2.5, 3.0}));
  EXPECT_EQ(r.GetList<double>("gains", 3).size(), 3u);
  EXPECT_EQ(ErrorOf([&] { r.GetList<double>("gains", 12); }), "t.yaml: gains: expected 12 values, got 3");
  EXPECT_EQ(ErrorOf([&] { r.GetList<int>("mixed"); }), "t.yaml: mixed[1]: expected an integer, got 'x'");
  EXPECT_EQ(ErrorOf([&] { r.GetList<int>("scalar"); }), "t.yaml: scalar: expected a list, got '4'");
  EXPECT_EQ(ErrorOf([&] { r.GetList<int>("absent"); }), "t.yaml: absent: required key is missing");
}

TEST(YamlReaderTest, ChildrenCarryTheirPath) {
  const YamlReader r =
      Parse("a:\n  b:\n    c: x\nitems:\n  - {n: 1}\n  - {n: y}\nnot_map: 3\nbad_items: [1]\n");
  EXPECT_EQ(r.Child("a").Child("b").PathOf("c"), "a.b.c");
  EXPECT_EQ(ErrorOf([&] { r.Child("a").Child("b").Get<int>("c"); }),
            "t.yaml: a.b.c: expected an integer, got 'x'");
  const std::vector<YamlReader> items = r.ChildList("items");
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].Get<int>("n"), 1);
  EXPECT_EQ(ErrorOf([&] { items[1].Get<int>("n"); }), "t.yaml: items[1].n: expected an integer, got 'y'");
  EXPECT_EQ(ErrorOf([&] { r.Child("not_map"); }), "t.yaml: not_map: expected a mapping, got '3'");
  EXPECT_EQ(ErrorOf([&] { r.Child("absent"); }), "t.yaml: absent: required section is missing");
  EXPECT_EQ(ErrorOf([&] { r.ChildList("bad_items"); }), "t.yaml: bad_items[0]: expected a mapping, got '1'");
}

TEST(YamlReaderTest, UnknownKeysAreRejectedPerMapping) {
  const YamlReader r = Parse("used: 1\nsection:\n  known: 2\n  typo: 3\n");
  r.Get<int>("used");
  const YamlReader section = r.Child("section");
  r.RejectUnknownKeys();  // the root's keys were all asked for
  section.Get<int>("known");
  EXPECT_EQ(ErrorOf([&] { section.RejectUnknownKeys(); }), "t.yaml: section.typo: unknown key");
}

TEST(YamlReaderTest, HasCountsAsReadingTheKey) {
  const YamlReader r = Parse("optional_flag: true\n");
  EXPECT_TRUE(r.Has("optional_flag"));
  EXPECT_FALSE(r.Has("other"));
  r.RejectUnknownKeys();
}

TEST(YamlReaderTest, KeysComeInFileOrder) {
  EXPECT_EQ(Parse("z: 1\na: 2\nm: 3\n").Keys(), (std::vector<std::string>{"z", "a", "m"}));
}

TEST(YamlReaderTest, FailNamesFileAndPath) {
  const YamlReader r = Parse("s:\n  k: 1\n");
  EXPECT_EQ(ErrorOf([&] { r.Child("s").Fail("k", "custom problem"); }), "t.yaml: s.k: custom problem");
}

TEST(YamlReaderTest, SyntaxErrorNamesFileAndLine) {
  const std::string error = ErrorOf([] { YamlReader::FromString("a: 1\nb: [unclosed\n", "t.yaml"); });
  EXPECT_EQ(error.rfind("t.yaml: YAML syntax error at line ", 0), 0u) << error;
}

TEST(YamlReaderTest, TopLevelMustBeAMapping) {
  EXPECT_EQ(ErrorOf([] { YamlReader::FromString("- 1\n- 2\n", "t.yaml"); }),
            "t.yaml: expected a mapping at the top level");
  EXPECT_EQ(ErrorOf([] { YamlReader::FromString("", "t.yaml"); }),
            "t.yaml: expected a mapping at the top level");
}

TEST(YamlReaderTest, FilesAreReadAndNamed) {
  const std::string path = BURROW_BINARY_DIR "/tests/yaml_reader_test_file.yaml";
  std::ofstream(path) << "rate: fast\n";
  const YamlReader r = YamlReader::FromFile(path);
  EXPECT_EQ(r.file(), path);
  EXPECT_EQ(ErrorOf([&] { r.Get<int>("rate"); }), path + ": rate: expected an integer, got 'fast'");
  EXPECT_EQ(ErrorOf([] { YamlReader::FromFile("/nonexistent/x.yaml"); }),
            "/nonexistent/x.yaml: cannot open file");
}

TEST(YamlReaderTest, RelativePathsResolveAgainstTheFile) {
  const YamlReader nested = YamlReader::FromString("a: 1\n", "config/robots/go2/robot.yaml");
  EXPECT_EQ(nested.Directory(), "config/robots/go2");
  EXPECT_EQ(nested.ResolvePath("go2.urdf"), "config/robots/go2/go2.urdf");
  EXPECT_EQ(nested.ResolvePath("/abs/go2.urdf"), "/abs/go2.urdf");
  EXPECT_EQ(YamlReader::FromString("a: 1\n", "robot.yaml").ResolvePath("go2.urdf"), "./go2.urdf");
  EXPECT_EQ(YamlReader::FromString("a: 1\n", "/robot.yaml").ResolvePath("go2.urdf"), "/go2.urdf");
}

}  // namespace
}  // namespace burrow::common
