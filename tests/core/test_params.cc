#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/error.h"
#include "core/params.h"
#include "support/config_error.h"

namespace carbench::core {
namespace {

struct Inner {
  double tau_s = 0.08;
  int ticks = 1320;
  template <class V>
  void visit(V& v) {
    v.num("tau_s", tau_s, {.unit = "s", .min = 0.001, .max = 2.0, .doc = "lag"});
    v.integer("ticks", ticks, {.unit = "", .min = 1, .max = 100000, .doc = "ticks"});
  }
};

struct Outer {
  Inner motor;
  bool on = true;
  std::string mode = "clip";
  template <class V>
  void visit(V& v) {
    v.section("motor", motor);
    v.flag("on", on, "switch");
    v.choice("mode", mode, {"clip", "scale"}, "saturation");
  }
};

std::string errorOf(const Json& j) {
  return test_support::errorOf([&] { readParams<Outer>(&j, "scenario.json"); });
}

TEST(Params, DefaultsWhenAbsent) {
  const Outer o = readParams<Outer>(nullptr, "x");
  EXPECT_EQ(o.motor.tau_s, 0.08);
  EXPECT_EQ(o.mode, "clip");
}

TEST(Params, ReadsValues) {
  const Json j = Json::parse(R"({"motor": {"tau_s": 0.12, "ticks": 10}, "on": false, "mode": "scale"})");
  const Outer o = readParams<Outer>(&j, "x");
  EXPECT_EQ(o.motor.tau_s, 0.12);
  EXPECT_EQ(o.motor.ticks, 10);
  EXPECT_FALSE(o.on);
  EXPECT_EQ(o.mode, "scale");
}

TEST(Params, UnknownKeyNamesFileAndFullKey) {
  const std::string e = errorOf(Json::parse(R"({"motor": {"tua_s": 0.1}})"));
  EXPECT_NE(e.find("scenario.json"), std::string::npos) << e;
  EXPECT_NE(e.find("motor.tua_s"), std::string::npos) << e;
}

TEST(Params, OutOfRangeNamesKeyAndRange) {
  const std::string e = errorOf(Json::parse(R"({"motor": {"tau_s": -1}})"));
  EXPECT_NE(e.find("motor.tau_s"), std::string::npos) << e;
  EXPECT_NE(e.find("[0.001, 2]"), std::string::npos) << e;
}

TEST(Params, WrongTypesAreErrors) {
  EXPECT_NE(errorOf(Json::parse(R"({"motor": {"tau_s": "fast"}})")).find("must be a number"), std::string::npos);
  EXPECT_NE(errorOf(Json::parse(R"({"motor": {"ticks": 1.5}})")).find("must be an integer"), std::string::npos);
  EXPECT_NE(errorOf(Json::parse(R"({"on": 1})")).find("true or false"), std::string::npos);
  EXPECT_NE(errorOf(Json::parse(R"({"mode": "wrap"})")).find("not one of: clip, scale"), std::string::npos);
  EXPECT_NE(errorOf(Json::parse(R"({"motor": 3})")).find("must be an object"), std::string::npos);
}

TEST(Params, RoundTripThroughJson) {
  Outer o;
  o.motor.tau_s = 0.5;
  o.mode = "scale";
  const Json j = toJson(o);
  const Outer back = readParams<Outer>(&j, "x");
  EXPECT_EQ(back.motor.tau_s, 0.5);
  EXPECT_EQ(back.mode, "scale");
}

TEST(Params, DocsListEveryKeyWithDefault) {
  const auto rows = describeParams<Outer>();
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].key, "motor.tau_s");
  EXPECT_EQ(rows[0].default_value, "0.08");
  EXPECT_EQ(rows[0].unit, "s");
  EXPECT_NE(formatParamTable(rows).find("| `motor.ticks` | 1320 |"), std::string::npos);
}

TEST(Params, OverridesParseJsonOrString) {
  Json j = Json::object();
  applyOverride(j, "motor.tau_s=0.2");
  applyOverride(j, "mode=scale");
  applyOverride(j, "on=false");
  EXPECT_EQ(j["motor"]["tau_s"].get<double>(), 0.2);
  EXPECT_EQ(j["mode"].get<std::string>(), "scale");
  EXPECT_FALSE(j["on"].get<bool>());
  EXPECT_THROW(applyOverride(j, "novalue"), ConfigError);
  EXPECT_THROW(applyOverride(j, "motor.tau_s.x=1"), ConfigError);
}

// A file with lists, a map, optional keys, a string-or-object value and a cross-field check.
struct Range {
  std::optional<double> lo;
  double hi = 1.0;
  template <class V>
  void visit(V& v) {
    v.num("lo", lo, {.unit = "m", .min = 0, .max = 10, .doc = "low end"});
    v.num("hi", hi, {.unit = "m", .min = 0, .max = 10, .doc = "high end"});
  }
  void validate(const ParamCheck& check) const {
    if (lo && *lo > hi) check.fail("lo must be <= hi");
  }
};

struct Plan {
  std::vector<std::int64_t> seeds;
  std::vector<Range> ranges;
  std::map<std::string, Range> named;
  std::variant<std::monostate, std::string, Range> target;
  Json extra = nullptr;
  template <class V>
  void visit(V& v) {
    v.list("seeds", seeds, {.min_size = 1, .doc = "seeds"});
    v.list("ranges", ranges, {.doc = "ranges"});
    v.map("named", named, {.item = "label", .doc = "named ranges"});
    v.oneOf("target", target, "a name or a range");
    v.value("extra", extra, "anything");
  }
};

std::string planError(const char* text) {
  const Json j = Json::parse(text);
  return test_support::errorOf([&] { readParams<Plan>(&j, "plan.json"); });
}

TEST(ParamsCollections, ReadListsMapsAndVariants) {
  const Json j = Json::parse(R"({"seeds": [3, 1], "ranges": [{"lo": 0.5}], "named": {"a": {"hi": 2}},
                                 "target": "home", "extra": {"k": [1]}})");
  const Plan p = readParams<Plan>(&j, "plan.json");
  EXPECT_EQ(p.seeds, (std::vector<std::int64_t>{3, 1}));
  ASSERT_EQ(p.ranges.size(), 1u);
  EXPECT_EQ(p.ranges[0].lo, 0.5);
  EXPECT_EQ(p.named.at("a").hi, 2.0);
  EXPECT_FALSE(p.named.at("a").lo.has_value());
  EXPECT_EQ(std::get<std::string>(p.target), "home");
  EXPECT_EQ(p.extra, Json::parse(R"({"k": [1]})"));
  const Json object_target = Json::parse(R"({"target": {"lo": 1, "hi": 3}})");
  EXPECT_EQ(std::get<Range>(readParams<Plan>(&object_target, "x").target).hi, 3.0);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(readParams<Plan>(nullptr, "x").target));
}

TEST(ParamsCollections, ErrorsNameTheFileAndTheFullKey) {
  EXPECT_EQ(planError(R"({"seeds": []})"), "plan.json: seeds must not be empty");
  EXPECT_EQ(planError(R"({"seeds": [1, "two"]})"), "plan.json: seeds[1] must be an integer, got string \"two\"");
  EXPECT_EQ(planError(R"({"ranges": [{"hi": 1}, {"lo": 11}]})"), "plan.json: ranges[1].lo = 11 is out of range [0, 10] m");
  EXPECT_EQ(planError(R"({"named": {"a": {"hi": 1, "colour": 2}}})"),
            "plan.json: unknown key named.a.colour (run `carbench params` for the list of keys)");
  EXPECT_EQ(planError(R"({"named": []})"), "plan.json: named must be an object, got array []");
  EXPECT_EQ(planError(R"({"target": 3})"), "plan.json: target must be a string or an object {lo, hi}, got number 3");
}

TEST(ParamsCollections, CrossFieldChecksRunWhereTheStructIsRead) {
  EXPECT_EQ(planError(R"({"ranges": [{"lo": 2}]})"), "plan.json: ranges[0].lo must be <= hi");
  EXPECT_EQ(planError(R"({"named": {"b": {"lo": 5, "hi": 4}}})"), "plan.json: named.b.lo must be <= hi");
  EXPECT_EQ(planError(R"({"target": {"lo": 3}})"), "plan.json: target.lo must be <= hi");
  const Json top = Json::parse(R"({"lo": 3})");
  EXPECT_EQ(test_support::errorOf([&] { readParams<Range>(&top, "r.json"); }), "r.json: lo must be <= hi");
}

TEST(ParamsCollections, WriteAndDocument) {
  const Json j = Json::parse(R"({"seeds": [2], "named": {"a": {"lo": 0.5, "hi": 2}}, "target": "home"})");
  const Json written = toJson(readParams<Plan>(&j, "x"));
  EXPECT_EQ(written["named"], j["named"]);
  EXPECT_EQ(written["target"], "home");
  EXPECT_FALSE(toJson(Plan{}).contains("target")) << "an absent variant stays absent";
  EXPECT_FALSE(toJson(Range{}).contains("lo")) << "an absent optional stays absent";
  std::vector<std::string> keys;
  for (const auto& row : describeParams<Plan>()) keys.push_back(row.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"seeds", "ranges", "ranges[].lo", "ranges[].hi", "named", "named.<label>.lo",
                                            "named.<label>.hi", "target", "target.lo", "target.hi", "extra"}));
  const auto rows = describeParams<Plan>();
  EXPECT_EQ(rows[2].default_value, "(none)");
  EXPECT_EQ(rows[7].default_value, "(none)");
  EXPECT_EQ(rows[7].range, "a string or an object {lo, hi}");
  EXPECT_EQ(rows[0].range, "a list, at least 1");
}

TEST(Params, MissingAndMalformedFiles) {
  EXPECT_THROW(loadJsonFile("/nonexistent/file.json"), ConfigError);
}

enum class Saturation { kClip, kScale };
constexpr EnumName<Saturation> kSaturationNames[] = {{Saturation::kClip, "clip"}, {Saturation::kScale, "scale"}};

// Outer with the mode as an enum: files, docs and errors must not tell the two apart.
struct EnumOuter {
  Inner motor;
  bool on = true;
  Saturation mode = Saturation::kClip;
  template <class V>
  void visit(V& v) {
    v.section("motor", motor);
    v.flag("on", on, "switch");
    v.choice("mode", mode, kSaturationNames, "saturation");
  }
};

TEST(Params, EnumChoiceReadsWritesAndDocumentsLikeAStringChoice) {
  const Json j = Json::parse(R"({"mode": "scale"})");
  EXPECT_EQ(readParams<EnumOuter>(&j, "x").mode, Saturation::kScale);
  EXPECT_EQ(readParams<EnumOuter>(nullptr, "x").mode, Saturation::kClip);
  EXPECT_EQ(toJson(readParams<EnumOuter>(&j, "x")).dump(), toJson(readParams<Outer>(&j, "x")).dump());
  EXPECT_EQ(formatParamTable(describeParams<EnumOuter>()), formatParamTable(describeParams<Outer>()));
  auto enumError = [](const Json& bad) {
    try {
      readParams<EnumOuter>(&bad, "scenario.json");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  for (const char* bad : {R"({"mode": "wrap"})", R"({"mode": 3})"}) {
    const Json b = Json::parse(bad);
    EXPECT_EQ(enumError(b), errorOf(b)) << bad;
  }
  EXPECT_EQ(enumError(Json::parse(R"({"mode": "wrap"})")), "scenario.json: mode = \"wrap\" is not one of: clip, scale");
}

struct Interval {
  double lo = 0.0;
  double hi = 1.0;
  template <class V>
  void visit(V& v) {
    v.num("lo", lo, {.unit = "m", .doc = "low"});
    v.num("hi", hi, {.unit = "m", .doc = "high"});
  }
  void validate(const ParamCheck& check) const { check.notAbove("lo", lo, "hi", hi); }
};

struct WithRange {
  Interval range;
  template <class V>
  void visit(V& v) {
    v.section("range", range);
  }
};

TEST(Params, ValidateRunsOnceAfterReadingWithFileAndFullKeys) {
  const Json ok = Json::parse(R"({"lo": 0.5, "hi": 0.5})");
  EXPECT_EQ(readParams<Interval>(&ok, "x").lo, 0.5);
  const Json bad = Json::parse(R"({"range": {"lo": 2, "hi": 1.5}})");
  try {
    readParams<WithRange>(&bad, "scenario.json", "stack.");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "scenario.json: stack.range.lo = 2 must not exceed stack.range.hi = 1.5");
  }
  const Json top = Json::parse(R"({"type": "r", "lo": 3})");
  EXPECT_THROW(readComponentParams<Interval>(&top, "x", "c."), ConfigError);
}

}  // namespace
}  // namespace carbench::core
