#include "fuzz/targets.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "batch/validate.h"
#include "core/error.h"
#include "core/map_io.h"
#include "io/ros_bag.h"
#include "slam/carmen.h"
#include "slam/pose_graph.h"

namespace carbench::fuzz {
namespace {

namespace fs = std::filesystem;

void writeBytes(const std::string& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}


// Scenario, suite, league, sweep and gate files through `carbench validate`'s own code, which
// parses, expands and builds the world and stack of what the file names. The input sits in
// work/cfg/suites/ beside links to every shipped scenario in work/cfg/, so the relative names
// the shipped suites and sweeps use ("../standard_track.json") resolve.
void runConfig(const std::string& input, const std::string& work) {
  const fs::path cfg = fs::path(work) / "cfg";
  if (!fs::exists(cfg / "suites")) {
    fs::create_directories(cfg / "suites");
    for (const auto& e : fs::directory_iterator(fs::path(CARBENCH_SOURCE_DIR) / "scenarios")) {
      if (e.path().extension() == ".json") fs::create_symlink(e.path(), cfg / e.path().filename());
    }
  }
  const std::string file = (cfg / "suites" / "fuzz.json").string();
  writeBytes(file, input);
  batch::validateFile(file, {});
}

void runG2o(const std::string& input, const std::string&) {
  int skipped = 0;
  slam::parseG2o(input, "fuzz.g2o", &skipped);
}

void runCarmen(const std::string& input, const std::string&) { slam::parseCarmen(input, "fuzz.clf"); }

// A map_server map: the YAML, a NUL byte, then the image (PGM or PNG), written as map.yaml and
// map.img (seeds name their image map.img).
void runMap(const std::string& input, const std::string& work) {
  const std::size_t split = input.find('\0');
  writeBytes(work + "/map.yaml", input.substr(0, split));
  writeBytes(work + "/map.img", split == std::string::npos ? std::string() : input.substr(split + 1));
  core::readMapYaml(work + "/map.yaml");
}

std::string mapSeed(const std::string& yaml_file) {
  std::string yaml = readBytes(yaml_file);
  std::string image_file;
  std::istringstream lines(yaml);
  std::string out;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("image:", 0) == 0) {
      image_file = (fs::path(yaml_file).parent_path() / line.substr(line.find_first_not_of(" ", 6))).string();
      line = "image: map.img";
    }
    out += line + "\n";
  }
  return out + std::string(1, '\0') + readBytes(image_file);
}

void runBag(const std::string& input, const std::string& work) {
  const std::string file = work + "/fuzz.bag";
  writeBytes(file, input);
  io::bagTopics(file);
  io::readBag(file);
}

// A bag with one message of every type carbench decodes, short enough for byte edits to land
// in headers as often as in payloads.
std::string writeSeedBag(const std::string& work) {
  const std::string file = work + "/seed.bag";
  io::BagWriter bag(file);
  io::ScanRecord scan;
  scan.stamp = 0.1;
  scan.ranges = {1.0f, 2.0f, 0.5f, 3.0f};
  bag.write("/scan", 100000000, scan);
  bag.write("/cmd_vel", 110000000, io::TwistRecord{});
  bag.write("/imu", 120000000, io::ImuRecord{});
  io::JointStateRecord joints;
  joints.name = {"wheel_left_joint", "wheel_right_joint"};
  joints.position = {0.1, 0.2};
  joints.velocity = {1.0, 1.1};
  bag.write("/joint_states", 130000000, joints);
  bag.write("/odom", 140000000, io::OdometryRecord{});
  io::PathRecord path;
  path.poses.resize(2);
  bag.write("/path", 150000000, path);
  io::TfRecord tf;
  tf.transforms.resize(1);
  bag.write("/tf", 160000000, tf);
  bag.write("/note", 170000000, io::StringRecord{"carbench"});
  bag.close();
  return file;
}

}  // namespace

std::string readBytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const std::vector<Target>& targets() {
  static const std::vector<Target> table = {
      {"config", "scenario, suite, league, sweep and gate JSON through `carbench validate`",
       {"scenarios/*.json", "scenarios/suites/*.json", "scenarios/sweeps/*.json", "fuzz/corpus/config/*"},
       runConfig},
      {"g2o", "g2o pose graphs (slam::parseG2o, what `carbench posegraph` reads)", {"fuzz/corpus/g2o/*"}, runG2o},
      {"carmen", "CARMEN .clf logs (slam::parseCarmen, what `carbench slam` reads)", {"fuzz/corpus/carmen/*"},
       runCarmen},
      {"map", "map_server YAML + PGM/PNG maps (core::readMapYaml, what world.file and `carbench map` read)",
       {"worlds/*.yaml", "fuzz/corpus/map/*.yaml"}, runMap, mapSeed},
      {"bag", "ROS 1 bags (io::bagTopics + io::readBag, what `carbench tum`, `score` and `replay` read)",
       {"fuzz/corpus/bag/*"}, runBag},
  };
  return table;
}

const Target* findTarget(const std::string& name) {
  for (const auto& t : targets()) {
    if (name == t.name) return &t;
  }
  return nullptr;
}

std::vector<std::string> generatedSeeds(const Target& target, const std::string& work) {
  if (std::string(target.name) == "bag") return {writeSeedBag(work)};
  return {};
}

}  // namespace carbench::fuzz
