// The settings field tables: JSON both ways, defaults for missing fields,
// errors that name the source and the field, sections, checks and the
// listings derived from one table.
#include "nmc/core/settings.h"
#include "nmc/core/test_files.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace nmc {
namespace {

enum class Mode { kFast, kSlow };
const EnumNames<Mode>& ModeNames() {
  static const EnumNames<Mode> n = {{Mode::kFast, "fast"}, {Mode::kSlow, "slow"}};
  return n;
}

struct Inner {
  double rate = 0.5;
  bool on = true;
};
const FieldTable<Inner>& InnerFields() {
  static const FieldTable<Inner> t = FieldTable<Inner>("Inner", "inner setting")
                                         .Real("rate", &Inner::rate, Range::ClosedOpen(0, 1), "a rate")
                                         .Bool("on", &Inner::on, "a switch");
  return t;
}

struct Outer {
  int count = 3;
  int64_t steps = 100;
  uint64_t seed = 7;
  float scale = 2.5f;
  std::string opt = "adam";
  Mode mode = Mode::kSlow;
  std::vector<int> widths = {1, 2};
  Inner inner;
  int lo = 1, hi = 2;
};
const FieldTable<Outer>& OuterFields() {
  static const FieldTable<Outer> t =
      FieldTable<Outer>("Outer", "outer setting")
          .Int("count", &Outer::count, 1, 10, "how many")
          .Int("steps", &Outer::steps, 0, int64_t{1} << 40, "how long")
          .Seed("seed", &Outer::seed, "the seed")
          .Real("scale", &Outer::scale, Range::Above(0), "a float")
          .String("opt", &Outer::opt, {"adam", "sgd"}, "an optimizer")
          .Enum("mode", &Outer::mode, ModeNames(), "a mode")
          .IntList("widths", &Outer::widths, 2, 1, 100, "two widths")
          .Section("inner", &Outer::inner, InnerFields(), "nested")
          .Int("lo", &Outer::lo, 0, 100, "low")
          .Int("hi", &Outer::hi, 0, 100, "high")
          .Ignore("note")
          .Check([](const Outer& o, const FieldTable<Outer>::FailFn& fail) {
            if (o.lo > o.hi) fail("hi", "must be >= lo");
          });
  return t;
}

using testing::ErrorOf;

Outer Read(const std::string& text) {
  const Json j = ParseJson(text, "f.json");
  return OuterFields().FromJson(JsonReader(j, "f.json"));
}

TEST(SettingsTest, RoundTripsEveryKindOfField) {
  Outer o;
  o.count = 9;
  o.steps = int64_t{1} << 35;
  o.seed = UINT64_MAX;
  o.scale = 0.25f;
  o.opt = "sgd";
  o.mode = Mode::kFast;
  o.widths = {5, 6};
  o.inner.rate = 0.125;
  o.inner.on = false;
  const Json j = OuterFields().ToJson(o);
  EXPECT_EQ(j["mode"], "fast");
  EXPECT_EQ(j["inner"]["rate"], 0.125);
  const Outer back = OuterFields().FromJson(JsonReader(j, "x"));
  EXPECT_EQ(OuterFields().ToJson(back), j);
  EXPECT_EQ(back.seed, UINT64_MAX);
  EXPECT_EQ(back.widths, (std::vector<int>{5, 6}));
}

TEST(SettingsTest, MissingFieldsKeepTheBaseAndIgnoredKeysAreSkipped) {
  const Outer o = Read(R"({"count": 4, "inner": {"on": false}, "note": "free text"})");
  EXPECT_EQ(o.count, 4);
  EXPECT_EQ(o.steps, 100);
  EXPECT_FALSE(o.inner.on);
  EXPECT_DOUBLE_EQ(o.inner.rate, 0.5);
  Outer base;
  base.steps = 5;
  const Json j = ParseJson(R"({"count": 2})", "f.json");
  EXPECT_EQ(OuterFields().FromJson(JsonReader(j, "f.json"), base).steps, 5);
}

TEST(SettingsTest, ErrorsNameTheSourceTheFieldAndTheExpectation) {
  auto has = [](const std::string& msg, std::vector<std::string> parts) {
    for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << p << " not in: " << msg;
  };
  has(ErrorOf([] { Read(R"({"cuont": 4})"); }), {"f.json", "cuont", "unknown outer setting"});
  has(ErrorOf([] { Read(R"({"count": 11})"); }), {"f.json", "count", "[1, 10]", "11"});
  has(ErrorOf([] { Read(R"({"count": 1.5})"); }), {"count", "integer"});
  has(ErrorOf([] { Read(R"({"scale": 0})"); }), {"scale", "> 0"});
  has(ErrorOf([] { Read(R"({"opt": "adamw"})"); }), {"opt", "'adamw' is not one of adam | sgd"});
  has(ErrorOf([] { Read(R"({"mode": "medium"})"); }), {"mode", "'medium' is not one of fast, slow"});
  has(ErrorOf([] { Read(R"({"widths": [1, 2, 3]})"); }), {"widths", "expected 2 values"});
  has(ErrorOf([] { Read(R"({"widths": [1, 200]})"); }), {"widths[1]", "[1, 100]"});
  has(ErrorOf([] { Read(R"({"inner": {"rate": 1}})"); }), {"inner.rate", "[0, 1)"});
  has(ErrorOf([] { Read(R"({"inner": {"speed": 1}})"); }), {"inner.speed", "unknown inner setting"});
  has(ErrorOf([] { Read(R"({"lo": 5, "hi": 4})"); }), {"f.json", "hi", "must be >= lo"});
  has(ErrorOf([] { Read(R"({"seed": -1})"); }), {"seed", "non-negative"});
  has(ErrorOf([] { Read(R"([1, 2])"); }), {"f.json", "expected an object"});
}

TEST(SettingsTest, ValidateChecksAStructBuiltInCodeAndIntBoundsGiveTheFlagsRange) {
  Outer ok;
  OuterFields().Validate(ok, "code settings");  // the defaults pass
  Outer bad;
  bad.count = 11;
  const std::string msg = ErrorOf([&] { OuterFields().Validate(bad, "code settings"); });
  for (const char* part : {"code settings", "count", "[1, 10]", "11"})
    EXPECT_NE(msg.find(part), std::string::npos) << part << " not in: " << msg;
  Outer crossed;
  crossed.lo = 5;
  crossed.hi = 4;
  EXPECT_NE(ErrorOf([&] { OuterFields().Validate(crossed, "code settings"); }).find("must be >= lo"),
            std::string::npos);
  EXPECT_EQ(OuterFields().IntBounds("count"), (std::pair<int64_t, int64_t>{1, 10}));
  EXPECT_EQ(OuterFields().IntBounds("steps").second, int64_t{1} << 40);
  EXPECT_ANY_THROW(OuterFields().IntBounds("scale"));  // not an int field
}

TEST(SettingsTest, RequiredFieldsMustBePresent) {
  struct R {
    int a = 1;
  };
  static const FieldTable<R> t = FieldTable<R>("R", "r setting").Int("a", &R::a, 0, 9, "a").Required();
  const Json empty = Json::object();
  EXPECT_NE(ErrorOf([&] { t.FromJson(JsonReader(empty, "r.json")); }).find("'a'"), std::string::npos);
  EXPECT_NE(t.Info()[0].range.find("required"), std::string::npos);
}

TEST(SettingsTest, ListingsComeFromTheTable) {
  const std::vector<FieldInfo> info = OuterFields().Info();
  std::vector<std::string> names;
  for (const FieldInfo& f : info) names.push_back(f.name);
  // Sections are flattened to the keys --set takes.
  EXPECT_EQ(names, (std::vector<std::string>{"count", "steps", "seed", "scale", "opt", "mode",
                                             "widths", "inner.rate", "inner.on", "lo", "hi"}));
  EXPECT_EQ(info[0].value, "3");
  EXPECT_EQ(info[0].range, "[1, 10]");
  EXPECT_EQ(info[5].value, "\"slow\"");
  const std::string md = FieldsMarkdown(info);
  EXPECT_NE(md.find("| `inner.rate` | `0.5` | [0, 1) | a rate |"), std::string::npos) << md;
  EXPECT_NE(md.find("adam \\| sgd"), std::string::npos) << "pipes escaped in cells";
  EXPECT_NE(FieldsText(info).find("inner.on"), std::string::npos);
}

TEST(SettingsTest, RangesAndEnumNames) {
  EXPECT_TRUE(Range::Closed(0, 1).Contains(1));
  EXPECT_FALSE(Range::Open(0, 1).Contains(0));
  EXPECT_FALSE(Range::Any().Contains(std::numeric_limits<double>::infinity()));
  EXPECT_EQ(Range::OpenClosed(0, 2).Text(), "(0, 2]");
  EXPECT_EQ(Range::AtLeast(0).Text(), ">= 0");
  EXPECT_EQ(Range::Any().Text(), "any");
  EXPECT_EQ(ModeNames().Name(Mode::kFast), std::string("fast"));
  EXPECT_EQ(*ModeNames().Find("slow"), Mode::kSlow);
  EXPECT_FALSE(ModeNames().Find("Slow"));
  EXPECT_NE(ErrorOf([] { ModeNames().Parse("x", "--mode", "mode"); }).find("--mode"),
            std::string::npos);
}

}  // namespace
}  // namespace nmc
