// The registry: construction by name, parameters, errors that name the file and the key, docs.
#include <gtest/gtest.h>

#include "support/config_error.h"

#include <functional>
#include <set>
#include <string>

#include "control/controller.h"
#include "control/pid.h"
#include "control/pure_pursuit.h"
#include "control/sliding_mode.h"
#include "control/stanley.h"
#include "core/error.h"

namespace carbench::control {
namespace {

using core::Json;

using test_support::errorOf;

std::string makeError(const char* json) {
  const Json j = Json::parse(json);
  return errorOf([&] { makeController(&j, "scenario.json"); });
}

TEST(Registry, TypesAndDefault) {
  EXPECT_EQ(controllerTypes(), (std::vector<std::string>{"pure_pursuit", "stanley", "pid", "sliding_mode", "regulated_pure_pursuit", "mpc"}));
  auto c = makeController(nullptr, "scenario.json");
  auto* pp = dynamic_cast<PurePursuit*>(c.get());
  ASSERT_NE(pp, nullptr);
  EXPECT_TRUE(pp->params().tracking.delay_compensation);
  EXPECT_EQ(pp->params().lookahead.mode, LookaheadCurve::Mode::kFieldDefault);
  EXPECT_DOUBLE_EQ(pp->params().lookahead_gain, 0.5);
  EXPECT_DOUBLE_EQ(pp->params().tracking.delay_s, 0.08);
  EXPECT_DOUBLE_EQ(pp->params().tracking.yaw_rate_cutoff_hz, 10.0);
  EXPECT_DOUBLE_EQ(pp->params().tracking.goal_tolerance_m, 0.05);
  EXPECT_DOUBLE_EQ(pp->params().tracking.limits.max_linear, 0.7);
  EXPECT_DOUBLE_EQ(pp->params().tracking.limits.max_angular, 3.0);
  EXPECT_DOUBLE_EQ(pp->params().tracking.limits.max_linear_accel, 1.0);
  EXPECT_DOUBLE_EQ(pp->params().tracking.limits.max_angular_accel, 6.0);
  // A controller without a path is finished and commands zero.
  EXPECT_TRUE(c->finished());
  const core::Twist t = c->compute({}, 0.02);
  EXPECT_EQ(t.linear_x, 0.0);
  EXPECT_EQ(t.angular_z, 0.0);
}

TEST(Registry, BuildsEveryType) {
  const Json s = Json::parse(R"({"type": "stanley", "k_cross_track": 1.5, "limits": {"max_linear": 0.5}})");
  auto stanley = makeController(&s, "x");
  auto* st = dynamic_cast<Stanley*>(stanley.get());
  ASSERT_NE(st, nullptr);
  EXPECT_DOUBLE_EQ(st->params().k_cross_track, 1.5);
  EXPECT_DOUBLE_EQ(st->params().tracking.limits.max_linear, 0.5);
  EXPECT_FALSE(st->params().tracking.delay_compensation);

  const Json p = Json::parse(R"({"type": "pid", "kp": 3.0, "delay_compensation": true})");
  auto pid = makeController(&p, "x");
  ASSERT_NE(dynamic_cast<Pid*>(pid.get()), nullptr);
  EXPECT_DOUBLE_EQ(dynamic_cast<Pid*>(pid.get())->params().kp, 3.0);
  EXPECT_TRUE(dynamic_cast<Pid*>(pid.get())->params().tracking.delay_compensation);

  const Json m = Json::parse(R"({"type": "sliding_mode", "switching": "sat"})");
  auto smc = makeController(&m, "x");
  ASSERT_NE(dynamic_cast<SlidingMode*>(smc.get()), nullptr);
  EXPECT_EQ(dynamic_cast<SlidingMode*>(smc.get())->params().gains().switching, Switching::kSat);
}

TEST(Registry, SweptKeyFromOverride) {
  Json root = Json::object();
  core::applyOverride(root, "controller.lookahead_gain=0.8");
  core::applyOverride(root, "controller.lookahead.mode=gain");
  auto c = makeController(&root["controller"], "scenario.json");
  auto* pp = dynamic_cast<PurePursuit*>(c.get());
  ASSERT_NE(pp, nullptr);
  EXPECT_DOUBLE_EQ(pp->params().lookahead_gain, 0.8);
  EXPECT_NEAR(lookaheadDistance(pp->params().curve(), 0.5), 0.4, 1e-12);
}

TEST(Registry, UnknownKeysNameFileAndKey) {
  std::string e = makeError(R"({"type": "pure_pursuit", "lookahed_gain": 0.5})");
  EXPECT_NE(e.find("scenario.json"), std::string::npos) << e;
  EXPECT_NE(e.find("controller.lookahed_gain"), std::string::npos) << e;

  e = makeError(R"({"limits": {"max_lin": 0.5}})");
  EXPECT_NE(e.find("controller.limits.max_lin"), std::string::npos) << e;

  e = makeError(R"({"lookahead": {"mode": "table", "table": [[0.1, 0.2]], "tabel": 1}})");
  EXPECT_NE(e.find("controller.lookahead.tabel"), std::string::npos) << e;

  // A key of another controller type is unknown to this one.
  e = makeError(R"({"type": "stanley", "kp": 1.0})");
  EXPECT_NE(e.find("controller.kp"), std::string::npos) << e;
  e = makeError(R"({"type": "pid", "lookahead_gain": 1.0})");
  EXPECT_NE(e.find("controller.lookahead_gain"), std::string::npos) << e;
  e = makeError(R"({"type": "sliding_mode", "k_cross_track": 1.0})");
  EXPECT_NE(e.find("controller.k_cross_track"), std::string::npos) << e;
}

TEST(Registry, BadTypeAndValues) {
  std::string e = makeError(R"({"type": "lqr"})");
  EXPECT_NE(e.find("controller.type"), std::string::npos) << e;
  EXPECT_NE(e.find("sliding_mode"), std::string::npos) << e;
  e = makeError(R"({"limits": {"max_linear": -1}})");
  EXPECT_NE(e.find("controller.limits.max_linear"), std::string::npos) << e;
  e = makeError(R"({"predict_with": "magic"})");
  EXPECT_NE(e.find("controller.predict_with"), std::string::npos) << e;
  e = makeError(R"({"lookahead_min_m": 0.5, "lookahead_max_m": 0.3})");
  EXPECT_NE(e.find("controller.lookahead_min_m = 0.5 must not exceed controller.lookahead_max_m = 0.3"), std::string::npos) << e;
  // A custom prefix is used in errors.
  const Json j = Json::parse(R"({"bogus": 1})");
  e = errorOf([&] { makeController(&j, "run.json", "stack.controller."); });
  EXPECT_NE(e.find("run.json"), std::string::npos) << e;
  EXPECT_NE(e.find("stack.controller.bogus"), std::string::npos) << e;
}

TEST(Registry, CrossFieldRulesAreLoadTimeErrors) {
  // The lookahead clamp needs min <= max: a contradiction is an error naming file and both keys.
  const Json j = Json::parse(R"({"type": "regulated_pure_pursuit", "min_lookahead_m": 1.0, "max_lookahead_m": 0.5})");
  const std::string e = errorOf([&] { makeController(&j, "run.json"); });
  EXPECT_NE(e.find("run.json: controller.min_lookahead_m = 1 must not exceed controller.max_lookahead_m = 0.5"),
            std::string::npos)
      << e;
  EXPECT_NE(errorOf([&] { effectiveControllerConfig(&j, "run.json"); }).find("controller.max_lookahead_m"), std::string::npos);
  const Json equal = Json::parse(R"({"type": "regulated_pure_pursuit", "min_lookahead_m": 0.5, "max_lookahead_m": 0.5})");
  EXPECT_EQ(errorOf([&] { makeController(&equal, "run.json"); }), "(no error)");
}

TEST(Registry, EnumChoicesReadAndWriteTheirNames) {
  const Json j = Json::parse(R"({"predict_with": "history", "lookahead_speed": "estimate", "lookahead": {"mode": "gain"}})");
  const PurePursuitParams p = readPurePursuitParams(&j, "x", "controller.");
  EXPECT_EQ(p.tracking.predict_with, PredictWith::kHistory);
  EXPECT_EQ(p.lookahead_speed, LookaheadSpeed::kEstimate);
  EXPECT_EQ(p.lookahead.mode, LookaheadCurve::Mode::kGain);
  const Json out = toJson(p);
  EXPECT_EQ(out["predict_with"], "history");
  EXPECT_EQ(out["lookahead_speed"], "estimate");
  EXPECT_EQ(out["lookahead"]["mode"], "gain");
}

TEST(Registry, LookaheadTableAndPolynomial) {
  const Json t = Json::parse(R"({"lookahead": {"mode": "table", "table": [[0.1, 0.15], [0.3, 0.25], [0.6, 0.4]]}})");
  const PurePursuitParams p = readPurePursuitParams(&t, "x", "controller.");
  ASSERT_EQ(p.lookahead.table.size(), 3u);
  EXPECT_NEAR(lookaheadDistance(p.curve(), 0.45), 0.325, 1e-12);

  const Json q = Json::parse(R"({"lookahead": {"mode": "polynomial", "polynomial": [0.1, 0.5]}, "lookahead_min_m": 0.05})");
  const PurePursuitParams pq = readPurePursuitParams(&q, "x", "controller.");
  EXPECT_NEAR(lookaheadDistance(pq.curve(), 0.4), 0.3, 1e-12);

  // A table kept in the file while another mode is swept is allowed (and unused).
  const Json kept = Json::parse(R"({"lookahead": {"mode": "gain", "table": [[0.1, 0.2]]}})");
  EXPECT_EQ(errorOf([&] { readPurePursuitParams(&kept, "x", "controller."); }), "(no error)");
}

TEST(Registry, LookaheadArrayErrorsNameTheKey) {
  std::string e = makeError(R"({"lookahead": {"mode": "table"}})");
  EXPECT_NE(e.find("controller.lookahead.table"), std::string::npos) << e;
  e = makeError(R"({"lookahead": {"mode": "table", "table": [[0.1, 0.2], [0.1, 0.3]]}})");
  EXPECT_NE(e.find("controller.lookahead.table[1]"), std::string::npos) << e;
  e = makeError(R"({"lookahead": {"mode": "table", "table": [[0.1, 0.2], [0.3]]}})");
  EXPECT_NE(e.find("controller.lookahead.table[1]"), std::string::npos) << e;
  e = makeError(R"({"lookahead": {"mode": "table", "table": [[0.1, -0.2]]}})");
  EXPECT_NE(e.find("controller.lookahead.table[0]"), std::string::npos) << e;
  e = makeError(R"({"lookahead": {"mode": "table", "table": 0.3}})");
  EXPECT_NE(e.find("controller.lookahead.table"), std::string::npos) << e;
  e = makeError(R"({"lookahead": {"mode": "polynomial"}})");
  EXPECT_NE(e.find("controller.lookahead.polynomial"), std::string::npos) << e;
  e = makeError(R"({"lookahead": {"mode": "polynomial", "polynomial": [0.1, "x"]}})");
  EXPECT_NE(e.find("controller.lookahead.polynomial[1]"), std::string::npos) << e;
  e = makeError(R"({"lookahead": 3})");
  EXPECT_NE(e.find("controller.lookahead"), std::string::npos) << e;
}

TEST(Registry, DescribeCoversEveryType) {
  const auto rows = describeControllers();
  std::set<std::string> keys;
  for (const auto& r : rows) {
    EXPECT_TRUE(keys.insert(r.key).second) << "duplicate row " << r.key;
    EXPECT_FALSE(r.doc.empty()) << r.key;
    // The rows become Markdown table rows: a '|' would split them.
    for (const std::string* f : {&r.doc, &r.range, &r.unit, &r.default_value}) {
      EXPECT_EQ(f->find('|'), std::string::npos) << r.key << ": " << *f;
    }
  }
  EXPECT_TRUE(keys.contains("controller.type"));
  for (const auto& t : controllerTypes()) {
    for (const char* k : {"limits.max_linear", "limits.max_angular", "limits.max_linear_accel", "limits.max_angular_accel",
                          "delay_compensation", "delay_s", "predict_with", "yaw_rate_cutoff_hz", "goal_tolerance_m"}) {
      EXPECT_TRUE(keys.contains("controller." + t + "." + k)) << t << " " << k;
    }
  }
  for (const char* k : {"lookahead.mode", "lookahead.table", "lookahead.polynomial", "lookahead_gain", "lookahead_min_m",
                        "lookahead_max_m", "lookahead_speed"}) {
    EXPECT_TRUE(keys.contains(std::string("controller.pure_pursuit.") + k)) << k;
  }
  for (const char* k : {"stanley.k_cross_track", "stanley.softening_mps", "stanley.k_heading", "pid.kp", "pid.ki",
                        "pid.kd", "pid.k_yaw", "pid.integral_max_radps", "pid.integral_zone_m", "sliding_mode.lambda",
                        "sliding_mode.boundary_layer", "sliding_mode.switching"}) {
    EXPECT_TRUE(keys.contains(std::string("controller.") + k)) << k;
  }
  // Defaults in the table: pure pursuit compensates the delay, the others do not by default.
  for (const auto& r : rows) {
    if (r.key == "controller.pure_pursuit.delay_compensation") {
      EXPECT_EQ(r.default_value, "true");
    }
    if (r.key == "controller.stanley.delay_compensation") {
      EXPECT_EQ(r.default_value, "false");
    }
    if (r.key == "controller.pure_pursuit.lookahead_gain") {
      EXPECT_EQ(r.default_value, "0.5");
    }
  }
  EXPECT_FALSE(core::formatParamTable(rows).empty());
}

TEST(Registry, EffectiveConfigRoundTrips) {
  for (const char* json : {R"({"type": "pure_pursuit", "lookahead": {"mode": "table", "table": [[0.1, 0.2], [0.5, 0.3]]}})",
                           R"({"type": "stanley", "k_heading": 2.5})", R"({"type": "pid", "ki": 0.0})",
                           R"({"type": "sliding_mode", "lambda": 2.0})", "null"}) {
    const Json in = Json::parse(json);
    const Json eff = effectiveControllerConfig(in.is_null() ? nullptr : &in, "x");
    ASSERT_TRUE(eff.contains("type")) << json;
    ASSERT_TRUE(eff.contains("limits")) << json;
    // The effective configuration is itself a valid, equivalent configuration.
    EXPECT_EQ(effectiveControllerConfig(&eff, "x"), eff) << json;
    EXPECT_EQ(errorOf([&] { makeController(&eff, "x"); }), "(no error)") << json;
  }
  const Json pp = Json::parse(R"({"lookahead": {"mode": "table", "table": [[0.1, 0.2], [0.5, 0.3]]}})");
  const Json eff = effectiveControllerConfig(&pp, "x");
  EXPECT_EQ(eff["lookahead"]["table"], Json::parse("[[0.1, 0.2], [0.5, 0.3]]"));
  EXPECT_EQ(eff["type"], "pure_pursuit");
}

}  // namespace
}  // namespace carbench::control
