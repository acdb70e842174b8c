#include "app/cli.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <chrono>
#include <deque>
#include <functional>
#include <optional>
#include <variant>
#include <map>
#include <memory>

#include <fmt/format.h>
#include <fmt/os.h>

#include "core/angles.h"
#include "core/error.h"
#include "core/files.h"
#include "core/params.h"
#include "batch/sweep.h"
#include "sim/car_params.h"
#include "sim/mujoco_util.h"
#include "scenario/results.h"
#include "scenario/scenario.h"
#include "sim/simulator.h"

namespace carbench::app {
namespace {

namespace fs = std::filesystem;
using core::Json;

// Options shared by commands that build a simulation: a config file plus --set overrides.
struct ConfigOptions {
  std::string config_file;
  std::vector<std::string> sets;

  void add(CLI::App* cmd) {
    cmd->add_option("--config", config_file, "JSON file with simulation parameters (see `carbench params`)")
        ->check(CLI::ExistingFile);
    cmd->add_option("--set", sets, "override one parameter, e.g. --set car.motor.tau_s=0.12 (repeatable)");
  }
  // The parameters with every override applied, and a name for error messages.
  std::pair<Json, std::string> load() const {
    Json j = config_file.empty() ? Json::object() : core::loadJsonFile(config_file);
    for (const auto& s : sets) core::applyOverride(j, s);
    std::string source = config_file.empty() ? "--set" : config_file;
    if (!config_file.empty() && !sets.empty()) source += " + --set";
    return {j, source};
  }
  sim::SimParams simParams() const {
    auto [j, source] = load();
    return sim::readSimParams(&j, source);
  }
};

// carbench model: the car's MJCF from parameters.
void addModel(CLI::App& app) {
  auto opts = std::make_shared<ConfigOptions>();
  auto out = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("model", "Write the car's MJCF generated from its parameters (models/diffcar.xml is the default)");
  opts->add(cmd);
  cmd->add_option("--out", *out, "output file (default: standard output)");
  commands().push_back({cmd, [opts, out] {
    const auto p = opts->simParams();
    p.car.validate("car");
    const std::string xml = sim::generateCarMjcf(p.car, p.mounts());
    if (out->empty()) std::fwrite(xml.data(), 1, xml.size(), stdout);
    else scenario::writeFileAtomic(*out, xml);
    return 0;
  }});
}

// carbench check: load model and world files, report MuJoCo warnings.
}  // namespace

// A URDF's meshes are converted as a run converts them; a world gets the default car.
std::string loadModelArgument(const std::string& f) {
  const std::string ext = fs::path(f).extension().string();
  sim::ModelPtr m;
  if (ext == ".xml" && core::isFile(f)) {
    m = sim::loadModelFile(f);
  } else {
    sim::WorldParams world;
    sim::CarParams car;
    if (ext == ".urdf") car.urdf = f;
    else world.file = f;
    m = sim::composeModel(sim::PhysicsParams{}, world, car, sim::SensorMounts{}, "check " + f);
  }
  return fmt::format("{} bodies, {} geoms", m->nbody, m->ngeom);
}

namespace {

void addCheck(CLI::App& app) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto* cmd = app.add_subcommand("check", "Load MJCF/URDF files (or world names) and report errors and MuJoCo warnings");
  cmd->add_option("files", *files,
                  "MJCF files (loaded as they are), URDF cars (on the flat world, as car.urdf), or worlds as world.file "
                  "takes them: a name (office), a generated world (barn:12, corridor:3), a map .yaml")->required();
  commands().push_back({cmd, [files] {
    int bad = 0;
    for (const auto& f : *files) {
      try {
        const std::string what = loadModelArgument(f);
        auto warnings = sim::takeMujocoWarnings();
        fmt::print("{}: ok ({}){}\n", f, what,
                   warnings.empty() ? "" : fmt::format(", {} warning(s)", warnings.size()));
        bad += warnings.empty() ? 0 : 1;
      } catch (const core::ConfigError& e) {
        fmt::print(stderr, "{}\n", e.what());
        ++bad;
      }
    }
    return bad == 0 ? 0 : 2;
  }});
}

// carbench params: the parameter table.
void addParams(CLI::App& app) {
  auto* cmd = app.add_subcommand("params", "List every scenario key (simulation, path, controllers, estimators), then every suite and sweep key, with its default, unit and range");
  auto json = std::make_shared<bool>(false);
  cmd->add_flag("--json", *json, "print the simulation defaults as a JSON configuration instead");
  commands().push_back({cmd, [json] {
    if (*json) fmt::print("{}\n", core::toJson(sim::SimParams{}).dump(2));
    else fmt::print("{}\n## Suite files\n\n{}\n## Sweep files\n\n{}", core::formatParamTable(scenario::describeScenarioKeys()),
                    core::formatParamTable(scenario::describeSuiteKeys()), core::formatParamTable(batch::describeSweepKeys()));
    return 0;
  }});
}

// carbench drive: open-loop drive with all sensors, the main job until the scenario runner.
struct DriveOptions {
  ConfigOptions config;
  double v = 0.4, omega = 0.0, duration = 10.0, command_rate = 50.0;
  std::uint64_t seed = 1;
  std::string out;
};

// What the sensors of an open-loop drive saw: message counts, wheel odometry from the encoders
// with the nominal geometry (as a stack would do it), the JP61's yaw change against the truth,
// and the ground-truth trajectory as CSV.
class DriveLog {
 public:
  DriveLog(double start_yaw, double wheel_radius_m, double track_m)
      : truth_yaw_(start_yaw), wheel_radius_m_(wheel_radius_m), track_m_(track_m) {}

  void add(const core::SensorMessage& msg) {
    std::visit([this](const auto& m) { onMessage(m); }, msg);
  }
  void print(const sim::Simulator& simulator) const;
  const std::string& csv() const { return csv_; }

 private:
  void onMessage(const core::LaserScan&) { ++counts_["lidar scans"]; }
  void onMessage(const core::Imu&) { ++counts_["imu samples"]; }
  void onMessage(const core::YawAngle& m) {
    ++counts_["jp61 readings"];
    if (!jp61_first_) {
      jp61_first_ = m.yaw;
      truth_at_first_jp61_ = truthAt(m.stamp);
    }
    jp61_last_ = m.yaw;
    truth_at_last_jp61_ = truthAt(m.stamp);
  }
  void onMessage(const core::WheelEncoders& m) {
    ++counts_["encoder samples"];
    if (last_enc_) {
      const double dl = (m.position[0] - last_enc_->position[0]) * wheel_radius_m_;
      const double dr = (m.position[1] - last_enc_->position[1]) * wheel_radius_m_;
      const double ds = (dl + dr) / 2, dth = (dr - dl) / track_m_;
      odom_ = odom_.compose({ds * std::cos(dth / 2), ds * std::sin(dth / 2), dth});
    }
    last_enc_ = m;
  }
  void onMessage(const core::GroundTruth& m) {
    ++counts_["ground truth samples"];
    truth_unwrapped_ += core::angleDiff(m.pose.yaw, truth_yaw_);
    truth_yaw_ = m.pose.yaw;
    truth_history_.emplace_back(m.stamp, truth_unwrapped_);
    if (truth_history_.size() > 100) truth_history_.pop_front();
    csv_ += fmt::format("{:.4f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.5f},{:.5f}\n", m.stamp, m.pose.x, m.pose.y,
                        m.position.z(), m.pose.yaw, m.linear_velocity.x(), m.angular_velocity.z(), m.wheel_speed[0],
                        m.wheel_speed[1]);
  }
  // The unwrapped true yaw at `stamp`: ground truth arrives without latency, so the truth for a
  // reading's stamp is already in the history.
  double truthAt(double stamp) const {
    for (auto it = truth_history_.rbegin(); it != truth_history_.rend(); ++it) {
      if (it->first <= stamp + 1e-9) return it->second;
    }
    return truth_history_.empty() ? 0.0 : truth_history_.front().second;
  }

  std::map<std::string, int> counts_;
  std::string csv_ = "t,x,y,z,yaw,vx,wz,wheel_left,wheel_right\n";
  core::Pose2 odom_;
  std::optional<core::WheelEncoders> last_enc_;
  std::optional<double> jp61_first_;
  double jp61_last_ = 0.0;
  double truth_yaw_, truth_unwrapped_ = 0.0, truth_at_first_jp61_ = 0.0, truth_at_last_jp61_ = 0.0;
  std::deque<std::pair<double, double>> truth_history_;  // (stamp, unwrapped yaw)
  double wheel_radius_m_, track_m_;
};

void DriveLog::print(const sim::Simulator& simulator) const {
  fmt::print("  wheel odometry: x {:+.4f} m, y {:+.4f} m, yaw {:+.4f} rad (nominal geometry)\n", odom_.x, odom_.y, odom_.yaw);
  if (jp61_first_) {
    const double jp = jp61_last_ - *jp61_first_, truth = truth_at_last_jp61_ - truth_at_first_jp61_;
    fmt::print("  jp61 yaw change {:+.5f} rad, truth {:+.5f} rad: error {:+.4f} deg (vibration power {:.3g} (m/s^2)^2)\n",
               jp, truth, core::radToDeg(jp - truth), simulator.jp61().meanVibrationPower());
  }
  for (const auto& [k, n] : counts_) fmt::print("  {:>22}: {}\n", k, n);
}

// Publishes the constant command at its rate and steps until the end, feeding `log`.
void driveOpenLoop(const DriveOptions& o, sim::Simulator& simulator, DriveLog& log) {
  core::PeriodicSchedule command_schedule(o.command_rate, 0.0);
  const core::Nanos end = core::toNanos(o.duration);
  while (simulator.now() < end) {
    if (command_schedule.due(simulator.now())) {
      command_schedule.advance();
      simulator.publish({simulator.time(), o.v, o.omega});
    }
    simulator.step();
    for (const auto& msg : simulator.takeDelivered()) log.add(msg);
  }
}

int runDrive(const DriveOptions& o) {
  if (!o.out.empty()) prepareOutputFile(o.out);
  const auto params = o.config.simParams();
  sim::Simulator simulator(params, o.seed, o.config.config_file.empty() ? "--set" : o.config.config_file);
  const auto start_truth = simulator.truth();
  DriveLog log(start_truth.pose.yaw, params.car.geometry.wheel_radius_m, params.car.nominalTrack());
  const auto wall_start = std::chrono::steady_clock::now();  // throughput report only
  driveOpenLoop(o, simulator, log);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const core::Pose2 moved = start_truth.pose.between(simulator.truth().pose);
  fmt::print("drive: world {}, v = {} m/s, omega = {} rad/s for {} s, seed {}\n", params.world.file, o.v, o.omega,
             o.duration, o.seed);
  fmt::print("  truth:          x {:+.4f} m, y {:+.4f} m, yaw {:+.4f} rad (in the start frame)\n", moved.x, moved.y,
             moved.yaw);
  log.print(simulator);
  fmt::print("  driver: {} commands applied, {} dropped from the queue\n", simulator.driver().processed(),
             simulator.driver().dropped());
  fmt::print("  {:.1f} simulated seconds per wall second\n", o.duration / std::max(wall, 1e-9));
  if (!o.out.empty()) {
    scenario::writeFileAtomic(o.out, log.csv());
    fmt::print("  trajectory written to {}\n", o.out);
  }
  return 0;
}

void addDrive(CLI::App& app) {
  auto o = std::make_shared<DriveOptions>();
  auto* cmd = app.add_subcommand("drive", "Drive the car open loop with a constant command and all sensors running; "
                                          "print what the sensors saw against the truth");
  o->config.add(cmd);
  cmd->add_option("--v", o->v, "commanded linear velocity (m/s)")->capture_default_str();
  cmd->add_option("--omega", o->omega, "commanded angular velocity (rad/s)")->capture_default_str();
  cmd->add_option("--duration", o->duration, "simulated time (s)")->capture_default_str()->check(CLI::Range(0.0, 36000.0));
  cmd->add_option("--command-rate", o->command_rate, "command publish rate (Hz)")->capture_default_str()->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--seed", o->seed, "random seed of every noise stream")->capture_default_str();
  cmd->add_option("--out", o->out, "write the ground-truth trajectory as CSV to this file");
  commands().push_back({cmd, [o] { return runDrive(*o); }});
}

}  // namespace

void addSimCommands(CLI::App& app) {
  addDrive(app);
  addModel(app);
  addCheck(app);
  addParams(app);
}

}  // namespace carbench::app
