// ROS interoperability: import-urdf, map export / mjcf; score, tum, calibrate, replay (ROS 1 bags, src/io).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "app/cli.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/files.h"
#include "core/map_io.h"
#include "io/bag_calibration.h"
#include "io/bag_recorder.h"
#include "io/bag_replay.h"
#include "io/bag_score.h"
#include "io/ros_bag.h"
#include "io/tum.h"
#include "scenario/results.h"
#include "scenario/scenario.h"
#include "sim/map_world.h"
#include "sim/urdf_import.h"
#include "sim/world.h"
#include "sim/world_map.h"

namespace carbench::app {
namespace {

namespace fs = std::filesystem;

void addScore(CLI::App& app) {
  auto o = std::make_shared<io::BagScoreOptions>();
  auto out = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("score", "Score a recorded ROS 1 bag (a real car or a simulated run) with the run metrics");
  cmd->add_option("--bag", o->bag, "the bag")->required()->check(CLI::ExistingFile);
  cmd->add_option("--path", o->path,
                  "reference path: a CSV (x,y[,yaw]), a scenario JSON (its path, scoring and criteria) or a topic in the bag "
                  "(default: the scenario a carbench bag recorded, else /path)");
  cmd->add_option("--out", *out, "output folder (default results/score/<bag name>)");
  cmd->add_flag("--force", *force, "write into an --out folder that holds other files (refused otherwise; an earlier result's folder is always rewritten)");
  cmd->add_option("--odom-topic", o->odom_topic, "nav_msgs/Odometry: the estimate")->capture_default_str();
  cmd->add_option("--cmd-topic", o->cmd_topic, "geometry_msgs/Twist: the commands")->capture_default_str();
  cmd->add_option("--pose-topic", o->pose_topic,
                  "geometry_msgs/PoseWithCovarianceStamped: the map-frame estimate, used instead of --odom-topic "
                  "(auto: /amcl_pose or /slam_pose when in the bag; none: never)")
      ->capture_default_str();
  cmd->add_option("--truth-topic", o->truth_topic, "nav_msgs/Odometry: the truth (when absent: the odometry topic)")->capture_default_str();
  cmd->add_option("--start", o->start_s, "start of the scored window, bag time in s (default: run_info, else the path's first stamp)");
  cmd->add_option("--end", o->end_s, "end of the scored window (default: run_info, else the first stop command)");
  cmd->add_option("--cmd-latency", o->cmd_latency_s, "commands were published this long after their control tick, s (default: run_info, else 0)");
  cmd->footer(
      "Writes DIR/result.json (the format of carbench run; metrics a bag cannot show are left out),\n"
      "DIR/trajectory.csv and DIR/config.json (what was scored: bag, topics, window).\n"
      "Examples:\n"
      "  carbench run scenarios/standard_track.json --bag run.bag && carbench score --bag run.bag\n"
      "  carbench score --bag car.bag --path scenarios/standard_track.json --odom-topic /odom");
  commands().push_back({cmd, [o, out, force] {
    io::BagScoreOptions opts = *o;
    if (!opts.path.empty() && opts.path.front() == '/' && !core::pathExists(opts.path)) {
      opts.path_topic = opts.path;  // a topic name
      opts.path.clear();
    }
    const std::string dir = out->empty() ? fmt::format("results/score/{}", fs::path(opts.bag).stem().string()) : *out;
    checkOutFolderFree(dir, {"result.json"}, *force);
    const io::BagScore s = io::scoreBag(opts);
    scenario::writeRunFolder(dir, s.scenario, s.result);
    fmt::print("{}: {} samples scored{}\n", opts.bag, s.result.trajectory.size(),
               s.truth_from_odometry ? " (no ground truth in the bag: the odometry topic is the truth)" : "");
    fmt::print("  estimate {}, reference path {}\n", s.scenario.resolved["estimate_topic"].get<std::string>(),
               s.scenario.resolved["path"].get<std::string>());
    printMetricsAndCriteria(s.result);
    fmt::print("  files in {}\n", dir);
    return s.result.pass ? 0 : 1;
  }});
}

// trajectory.csv of a run folder -> truth and estimate rows.
std::vector<scenario::TrajectoryRow> readTrajectoryCsv(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw core::ConfigError(fmt::format("{}: cannot read", file));
  std::string line;
  std::getline(in, line);
  if (line.rfind("t,truth_x,truth_y,truth_yaw,est_x,est_y,est_yaw", 0) != 0) {
    throw core::ConfigError(fmt::format("{}: line 1: not a carbench trajectory.csv header", file));
  }
  std::vector<scenario::TrajectoryRow> rows;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    scenario::TrajectoryRow r;
    if (!(ss >> r.t >> r.truth.x >> r.truth.y >> r.truth.yaw >> r.estimate.x >> r.estimate.y >> r.estimate.yaw)) {
      throw core::ConfigError(fmt::format("{}: line {}: expected numbers", file, n));
    }
    rows.push_back(r);
  }
  return rows;
}

std::string topicFileName(const std::string& topic) {
  std::string s = topic;
  while (!s.empty() && s.front() == '/') s.erase(0, 1);
  std::replace(s.begin(), s.end(), '/', '_');
  return s + ".tum";
}

void addTum(CLI::App& app) {
  auto input = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto topic_list = std::make_shared<std::vector<std::string>>();
  auto force = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("tum", "Export trajectories in TUM format (timestamp tx ty tz qx qy qz qw) for evo");
  cmd->add_option("input", *input, "a bag, or a run folder (its trajectory.csv)")->required()->check(CLI::ExistingPath);
  cmd->add_option("--out", *out, "output folder (created)")->required();
  cmd->add_flag("--force", *force, "write into an --out folder that holds other files (refused otherwise; one with .tum files is rewritten)");
  cmd->add_option("--topic", *topic_list,
                  "bag: nav_msgs/Odometry or geometry_msgs/PoseWithCovarianceStamped topics (default: /ground_truth/odom, "
                  "/odometry/filtered, /wheel_odom, /amcl_pose, /slam_pose where present)");
  cmd->footer(
      "A bag gives one TOPIC.tum per topic (slashes become underscores: ground_truth_odom.tum ...);\n"
      "a run folder gives truth.tum and estimate.tum. Every file is planar: z = 0 and a yaw-only quaternion.\n"
      "Then e.g.: evo_ape tum ground_truth_odom.tum odometry_filtered.tum (amcl_pose.tum: the map-frame estimate)");
  commands().push_back({cmd, [input, out, topic_list, force] {
    checkOutFolderFree(*out, {"*.tum"}, *force);
    OutFolder folder(*out);
    if (core::isFolder(*input)) {
      const auto rows = readTrajectoryCsv((fs::path(*input) / "trajectory.csv").string());
      io::writeTum((fs::path(*out) / "truth.tum").string(), io::tumFromTrajectory(rows, false));
      io::writeTum((fs::path(*out) / "estimate.tum").string(), io::tumFromTrajectory(rows, true));
      folder.keep();
      fmt::print("{} poses -> {}/truth.tum, {}/estimate.tum\n", rows.size(), *out, *out);
      return 0;
    }
    std::vector<std::string> wanted = *topic_list;
    if (wanted.empty()) {
      const auto info = io::bagTopics(*input);
      for (const char* t : {io::topics::kGroundTruth, io::topics::kFiltered, io::topics::kWheelOdom, io::topics::kAmclPose,
                            io::topics::kSlamPose}) {
        if (info.count(t) > 0) wanted.push_back(t);
      }
      if (wanted.empty()) throw core::ConfigError(fmt::format("{}: none of the default odometry topics is in the bag; name one with --topic", *input));
    }
    // Read everything first so that a bad topic leaves no partial export.
    std::vector<std::vector<io::TumPose>> all;
    for (const auto& t : wanted) all.push_back(io::tumFromBag(*input, t));
    for (std::size_t i = 0; i < wanted.size(); ++i) {
      const std::string file = (fs::path(*out) / topicFileName(wanted[i])).string();
      io::writeTum(file, all[i]);
      fmt::print("{}: {} poses -> {}\n", wanted[i], all[i].size(), file);
    }
    folder.keep();
    return 0;
  }});
}

void addCalibrate(CLI::App& app) {
  auto o = std::make_shared<io::BagCalibrationOptions>();
  auto scenario_file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("calibrate", "Estimate wheel radii and track width from encoders against a reference motion (Ceres)");
  cmd->add_option("bag", o->bag, "a bag with wheel joint states and a reference odometry (carbench run --bag, or a real car)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--reference-topic", o->reference_topic, "nav_msgs/Odometry: the reference motion")->capture_default_str();
  cmd->add_option("--reference-tum", o->reference_tum,
                  "the reference motion from a TUM trajectory instead (e.g. DIR/trajectory.tum of `carbench slam BAG --out DIR`)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--joint-topic", o->joint_topic, "sensor_msgs/JointState with the wheel angles")->capture_default_str();
  cmd->add_option("--left-joint", o->left_joint, "left drive joint name")->capture_default_str();
  cmd->add_option("--right-joint", o->right_joint, "right drive joint name")->capture_default_str();
  cmd->add_option("--scenario", *scenario_file, "take the nominal geometry from this scenario (car.geometry)");
  cmd->add_option("--radius", o->nominal_radius_m, "nominal wheel radius, m (start of the fit)")->capture_default_str();
  cmd->add_option("--track", o->nominal_track_m, "nominal track width, m")->capture_default_str();
  cmd->add_option("--window", o->fit.window_s, "length of one motion window, s")->capture_default_str()->check(CLI::Range(0.05, 100.0));
  cmd->add_option("--out", *out, "write the result as JSON here");
  cmd->footer(
      "Example (simulation with +1.5 mm on the left wheel and +3 mm track):\n"
      "  carbench run scenarios/figure_eight.json --set car.calibration.left_radius_error_m=0.0015 \\\n"
      "      --set car.calibration.track_error_m=0.003 --bag fig8.bag\n"
      "  carbench calibrate fig8.bag --scenario scenarios/figure_eight.json\n"
      "On a real car (no ground truth): scan-matched, loop-closed motion from the bag's own scans:\n"
      "  carbench slam car.bag --out slam && carbench calibrate car.bag --reference-tum slam/trajectory.tum");
  commands().push_back({cmd, [o, scenario_file, out] {
    io::BagCalibrationOptions opts = *o;
    if (!scenario_file->empty()) {
      const auto sc = scenario::loadScenario(*scenario_file);
      opts.nominal_radius_m = sc.sim.car.geometry.wheel_radius_m;
      opts.nominal_track_m = sc.sim.car.nominalTrack();
    }
    if (!out->empty()) prepareOutputFile(*out);
    const auto r = io::calibrateFromBag(opts);
    fmt::print("{}: {} windows, residual rms {:.2f} mm / {:.3f} deg, {}\n", opts.bag, r.windows, r.rms_xy_m * 1e3,
               core::radToDeg(r.rms_yaw_rad), r.converged ? "converged" : "NOT converged");
    fmt::print("  {:<18} {:>12} {:>12} {:>12}\n", "parameter", "estimate mm", "- nominal mm", "std mm");
    const double nominal[3] = {opts.nominal_radius_m, opts.nominal_radius_m, opts.nominal_track_m};
    const double value[3] = {r.left_radius_m, r.right_radius_m, r.track_m};
    const char* names[3] = {"left_radius_m", "right_radius_m", "track_m"};
    core::Json j{{"bag", opts.bag}, {"reference", opts.reference_tum.empty() ? opts.reference_topic : opts.reference_tum}, {"windows", r.windows},
                 {"converged", r.converged}, {"rms_xy_m", r.rms_xy_m}, {"rms_yaw_rad", r.rms_yaw_rad}};
    for (int i = 0; i < 3; ++i) {
      fmt::print("  {:<18} {:>12.3f} {:>+12.3f} {:>12.3f}\n", names[i], value[i] * 1e3, (value[i] - nominal[i]) * 1e3, r.stddev(i) * 1e3);
      j[names[i]] = {{"estimate", value[i]}, {"nominal", nominal[i]}, {"error", value[i] - nominal[i]}, {"stddev", r.stddev(i)}};
    }
    core::Json cov = core::Json::array();
    for (int a = 0; a < 3; ++a) cov.push_back({r.covariance(a, 0), r.covariance(a, 1), r.covariance(a, 2)});
    j["covariance"] = cov;
    j["covariance_order"] = {"left_radius_m", "right_radius_m", "track_m"};
    if (!out->empty()) core::writeFileAtomic(*out, j.dump(2) + "\n");
    return r.converged ? 0 : 1;
  }});
}

void addReplay(CLI::App& app) {
  auto o = std::make_shared<io::ReplayOptions>();
  auto scenario_file = std::make_shared<std::string>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto force = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("replay", "Feed a bag's recorded sensor topics to an estimator offline");
  cmd->add_option("--bag", o->bag, "the bag")->required()->check(CLI::ExistingFile);
  cmd->add_option("--scenario", *scenario_file, "estimator (type, parameters, timing), nominal geometry and start pose")->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", *sets, "override a scenario key, e.g. --set estimator.type=wheel_odometry (repeatable)");
  cmd->add_option("--out", *out, "folder for estimate.tum (the replayed estimates)");
  cmd->add_flag("--force", *force, "write into an --out folder that holds other files (refused otherwise; one with estimate.tum is rewritten)");
  cmd->footer(
      "Topics: /joint_states, /imu/data, /jp61/imu, /scan and /cmd_vel (see docs/ros.md). With /ground_truth/odom in the bag\n"
      "the position error of the replayed estimate is printed.\n"
      "Example: carbench replay --bag run.bag --scenario scenarios/standard_track.json --set estimator.type=ekf_jp61");
  commands().push_back({cmd, [o, scenario_file, sets, out, force] {
    const auto sc = scenario::loadScenario(*scenario_file, *sets);
    if (!out->empty()) checkOutFolderFree(*out, {"estimate.tum"}, *force);
    std::optional<OutFolder> folder;
    if (!out->empty()) folder.emplace(*out);
    const io::ReplayResult r = io::replayBag(sc, *o);
    if (r.estimates.empty()) throw core::ConfigError(fmt::format("{}: no estimate was produced", o->bag));
    const auto& last = r.estimates.back();
    fmt::print("{}: {} messages replayed, {} estimates; last at {:.2f} s: x {:.4f} y {:.4f} yaw {:.4f}\n", o->bag, r.messages,
               r.estimates.size(), last.stamp, last.pose.x, last.pose.y, last.pose.yaw);
    const auto info = io::bagTopics(o->bag);
    if (info.count(io::topics::kGroundTruth) > 0) {
      std::vector<io::OdometryRecord> truth;
      for (const auto& m : io::readBag(o->bag, {io::topics::kGroundTruth})) truth.push_back(std::get<io::OdometryRecord>(m.payload));
      double ss = 0.0;
      std::size_t n = 0, k = 0;
      for (const auto& e : r.estimates) {
        while (k + 1 < truth.size() && truth[k + 1].stamp <= e.stamp + 1e-9) ++k;
        if (std::abs(truth[k].stamp - e.stamp) > 0.011) continue;
        ss += std::pow(e.pose.x - truth[k].position.x(), 2) + std::pow(e.pose.y - truth[k].position.y(), 2);
        ++n;
      }
      if (n > 0) fmt::print("  position error against {}: rms {:.4f} m over {} estimates\n", io::topics::kGroundTruth, std::sqrt(ss / n), n);
    }
    if (!out->empty()) {
      std::vector<io::TumPose> poses;
      for (const auto& e : r.estimates) poses.push_back({e.stamp, Eigen::Vector3d(e.pose.x, e.pose.y, 0.0), io::yawQuaternion(e.pose.yaw)});
      io::writeTum((fs::path(*out) / "estimate.tum").string(), poses);
      folder->keep();
      fmt::print("  -> {}/estimate.tum\n", *out);
    }
    return 0;
  }});
}

struct MapOptions {
  std::string world;
  std::string out;
  sim::WorldMapParams params;
};

void addMap(CLI::App& app) {
  auto* map = app.add_subcommand("map", "ROS map_server maps: export a world's ground-truth map, or a map as MJCF");
  map->require_subcommand(1);
  auto o = std::make_shared<MapOptions>();
  auto* exp = map->add_subcommand("export", "Write a world's ground-truth occupancy map as BASE.yaml + BASE.pgm (map_server)");
  exp->add_option("world", o->world, "world name (worlds/), MJCF file or map .yaml")->required();
  exp->add_option("--out", o->out, "output base name, without extension")->required();
  exp->add_option("--resolution", o->params.resolution_m, "cell size, m")->capture_default_str()->check(CLI::Range(0.005, 1.0));
  exp->add_option("--z-min", o->params.z_min_m, "ignore obstacles below this height, m")->capture_default_str();
  exp->add_option("--z-max", o->params.z_max_m, "and above this height, m")->capture_default_str();
  exp->footer("Example: carbench map export office --out maps/office   # maps/office.yaml + maps/office.pgm");
  commands().push_back({exp, [o] {
    sim::WorldParams world;
    world.file = o->world;
    prepareOutputFile(o->out + ".yaml");
    const auto model = sim::composeModel(sim::PhysicsParams{}, world, sim::CarParams{}, sim::SensorMounts{}, o->world);
    const core::OccupancyGrid grid = sim::worldOccupancyGrid(model.get(), o->params);
    core::writeMapYaml(grid, o->out);
    int occupied = 0;
    for (auto v : grid.data) occupied += v >= 65 ? 1 : 0;
    fmt::print("{}: {} x {} cells at {} m ({} occupied) -> {}.yaml, {}.pgm\n", o->world, grid.width, grid.height,
               grid.resolution, occupied, o->out, o->out);
    return 0;
  }});
  auto m = std::make_shared<MapOptions>();
  auto* mjcf = map->add_subcommand("mjcf", "Write the MJCF world carbench generates from a map_server map");
  mjcf->add_option("map", m->world, "the map .yaml")->required()->check(CLI::ExistingFile);
  mjcf->add_option("--out", m->out, "the MJCF file")->required();
  commands().push_back({mjcf, [m] {
    prepareOutputFile(m->out);
    const core::OccupancyGrid grid = core::readMapYaml(m->world);
    core::writeFileAtomic(m->out, sim::mapWorldMjcf(grid, fs::path(m->world).stem().string()));
    fmt::print("{}: {} wall boxes -> {}\n", m->world, sim::mergeOccupiedCells(grid).size(), m->out);
    return 0;
  }});
}

void addImportUrdf(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto o = std::make_shared<sim::UrdfImportOptions>();
  auto* cmd = app.add_subcommand("import-urdf", "Convert a URDF car (Gazebo tags, DAE/STL/OBJ meshes) into a carbench car MJCF");
  cmd->add_option("urdf", *file, "the URDF (xacro-expanded)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", *out, "the MJCF file (default models/<robot name>.xml); converted meshes go to <out>_meshes/");
  cmd->add_option("--left-joint", o->left_wheel_joint, "left drive wheel joint")->capture_default_str();
  cmd->add_option("--right-joint", o->right_wheel_joint, "right drive wheel joint")->capture_default_str();
  cmd->footer(
      "A scenario can also name the URDF directly: --set car.urdf=models/turtlebot3_burger_like.urdf (then set\n"
      "car.geometry.wheel_radius_m and track_m to the values printed here, which the stack is told).\n"
      "Example: carbench import-urdf models/turtlebot3_burger_like.urdf --out /tmp/burger.xml");
  commands().push_back({cmd, [file, out, o] {
    sim::UrdfImportOptions opts = *o;
    // A first pass names the robot (and validates everything) before anything is written.
    const sim::UrdfCar probe_names = [&] {
      sim::UrdfImportOptions probe = opts;
      probe.mesh_dir = (fs::temp_directory_path() / "carbench_urdf_meshes").string();
      return sim::importUrdf(*file, sim::CarParams{}, probe);
    }();
    const std::string target = out->empty() ? fmt::format("models/{}.xml", probe_names.name) : *out;
    prepareOutputFile(target);
    const fs::path base = fs::path(target).replace_extension();
    opts.mesh_dir = base.string() + "_meshes";
    opts.model_dir = fs::path(target).has_parent_path() ? fs::path(target).parent_path().string() : ".";
    const sim::UrdfCar car = sim::importUrdf(*file, sim::CarParams{}, opts);
    core::writeFileAtomic(target, car.mjcf);
    fmt::print("{}: robot {} -> {} ({} mesh file(s) in {})\n", *file, car.name, target, car.meshes.size(), opts.mesh_dir);
    fmt::print("  wheel radius {:.4f} m, track {:.4f} m, mass {:.3f} kg, tyre mu {:.3g}, solref ({:.4g}, {:.4g})\n", car.wheel_radius_m,
               car.track_m, car.mass_kg, car.tyre_mu, -car.tyre_stiffness, -car.tyre_damping);
    for (const auto& n : car.notes) fmt::print("  note: {}\n", n);
    fmt::print("  in a scenario: --set car.urdf={} --set car.geometry.wheel_radius_m={:.4f} --set car.geometry.track_m={:.4f}\n",
               *file, car.wheel_radius_m, car.track_m);
    return 0;
  }});
}

}  // namespace

void addRosCommands(CLI::App& app) {
  addMap(app);
  addImportUrdf(app);
  addScore(app);
  addTum(app);
  addCalibrate(app);
  addReplay(app);
}

}  // namespace carbench::app
