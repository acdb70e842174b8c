#include <gtest/gtest.h>

#include <string>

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

struct Range {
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
  Range range;
  template <class V>
  void visit(V& v) {
    v.section("range", range);
  }
};

TEST(Params, ValidateRunsOnceAfterReadingWithFileAndFullKeys) {
  const Json ok = Json::parse(R"({"lo": 0.5, "hi": 0.5})");
  EXPECT_EQ(readParams<Range>(&ok, "x").lo, 0.5);
  const Json bad = Json::parse(R"({"range": {"lo": 2, "hi": 1.5}})");
  try {
    readParams<WithRange>(&bad, "scenario.json", "stack.");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "scenario.json: stack.range.lo = 2 must not exceed stack.range.hi = 1.5");
  }
  const Json top = Json::parse(R"({"type": "r", "lo": 3})");
  EXPECT_THROW(readComponentParams<Range>(&top, "x", "c."), ConfigError);
}

}  // namespace
}  // namespace carbench::core
