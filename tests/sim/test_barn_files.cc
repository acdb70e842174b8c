// BARN's files: the CSV and original (Gazebo .world + .npy) readers, the layout barn_dir names,
// and the cylinders' heights in the generated world.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "fixture.h"
#include "sim/barn_files.h"
#include "sim/world_gen.h"
#include "sim/world_map.h"
#include "support/config_error.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;
using test_support::errorOf;

constexpr double kTol = 1e-9;

const std::string kOriginal = (fs::path(CARBENCH_TEST_DATA_DIR) / "tests" / "data" / "barn_original").string();
const std::string kCsv = (fs::path(CARBENCH_TEST_DATA_DIR) / "data" / "barn").string();

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("carbench_barn_files_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string writeFile(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}

// A .npy file: version major.0, header dict `dict`, then `data`.
std::string npy(int major, const std::string& dict, const std::string& data) {
  std::string header = dict;
  const std::size_t len_bytes = major == 1 ? 2 : 4, fixed = 8 + len_bytes;
  while ((fixed + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  for (std::size_t i = 0; i < len_bytes; ++i) out += static_cast<char>((header.size() >> (8 * i)) & 0xff);
  return out + header + data;
}

template <class T>
std::string bytesOf(std::initializer_list<T> values) {
  std::string out;
  for (const T v : values) out.append(reinterpret_cast<const char*>(&v), sizeof v);  // the test hosts are little-endian
  return out;
}

std::string sdf(const std::string& models) {
  return R"(<sdf version='1.6'><world name='default'>
  <model name='ground_plane'><static>1</static><link name='link'><collision name='c'><geometry><plane><normal>0 0 1</normal></plane></geometry></collision></link></model>
  )" + models + "</world></sdf>";
}

std::string cylinderModel(const std::string& name, const std::string& pose, const std::string& extra = "<static>1</static>") {
  return "<model name='" + name + "'>" + extra + "<pose frame=''>" + pose +
         "</pose><link name='link'><collision name='collision'><geometry><cylinder><radius>0.1</radius><length>0.8</length>"
         "</cylinder></geometry></collision></link></model>\n";
}

TEST(BarnFiles, OriginalFilesGiveTheCsvCylindersAndReferenceLengths) {
  for (const std::uint64_t n : {0, 1, 17, 50, 99, 150, 199}) {
    SCOPED_TRACE(n);
    const BarnWorld original = loadBarnWorld(kOriginal, n), csv = loadBarnWorld(kCsv, n);
    EXPECT_EQ(original.files.layout, BarnLayout::kOriginal);
    EXPECT_EQ(csv.files.layout, BarnLayout::kCsv);
    EXPECT_TRUE(original.files.world.ends_with("world_" + std::to_string(n) + ".world.xz")) << original.files.world;
    ASSERT_EQ(original.cylinders.size(), csv.cylinders.size());
    for (std::size_t i = 0; i < csv.cylinders.size(); ++i) {
      const BarnCylinder &a = original.cylinders[i], &b = csv.cylinders[i];
      EXPECT_NEAR(a.x, b.x, kTol);
      EXPECT_NEAR(a.y, b.y, kTol);
      EXPECT_NEAR(a.radius, b.radius, kTol);
      EXPECT_NEAR(a.z, b.z, kTol);  // the CSVs' default is BARN's: centred at z = 0, 1 m long
      EXPECT_NEAR(a.length, b.length, kTol);
    }
    ASSERT_EQ(original.path.size(), csv.path.size());
    for (std::size_t i = 0; i < csv.path.size(); ++i) {
      EXPECT_NEAR(original.path[i].x, csv.path[i].x, kTol);
      EXPECT_NEAR(original.path[i].y, csv.path[i].y, kTol);
    }
    EXPECT_NEAR(original.reference_length_m, csv.reference_length_m, kTol);
    // The generated worlds differ only in the comment naming the source file.
    WorldGenParams p;
    p.barn_dir = kOriginal;
    const std::string a = generateWorld("barn:" + std::to_string(n), p, "t").mjcf, b = generateWorld("barn:" + std::to_string(n), {}, "t").mjcf;
    EXPECT_EQ(a.substr(a.find('\n')), b.substr(b.find('\n')));
  }
}

TEST(BarnFiles, ReferenceLengthIsRunPysStartCellsGoal) {
  // path_0.npy's first cells (26, 0), (26, 0), (25, 0) ...: run.py converts them with
  // x * 0.15 - 0.075 - 4.5, y * 0.15 + 0.075 + 5 and puts the start before them.
  const auto cells = readNpyPairs(kOriginal + "/path_files/path_0.npy");
  ASSERT_GE(cells.size(), 3u);
  EXPECT_EQ(cells[0][0], 26.0);
  EXPECT_EQ(cells[0][1], 0.0);
  const auto path = barnPathFromCells(cells);
  ASSERT_EQ(path.size(), cells.size() + 2);
  EXPECT_NEAR(path[1].x, -0.675, 1e-12);
  EXPECT_NEAR(path[1].y, 5.075, 1e-12);
  EXPECT_EQ(path.front().x, kBarnStart.x);
  EXPECT_EQ(path.back().y, kBarnGoal.y);
  EXPECT_NEAR(barnPathLength({{0, 0, 0}, {3, 4, 0}, {3, 4, 0}, {3, 5, 0}}), 6.0, 1e-15);
  EXPECT_NEAR(loadBarnWorld(kOriginal, 0).reference_length_m, 13.592297899509818, 1e-12);  // run.py's figure (Python)
}

TEST(BarnFiles, ACheckoutRootIsReadFromItsBarnFolder) {
  const fs::path root = freshDir("checkout");
  fs::create_directories(root / "jackal_helper" / "worlds");
  fs::create_directory_symlink(kOriginal, root / "jackal_helper" / "worlds" / "BARN");
  const BarnWorld w = loadBarnWorld(root.string(), 17);
  EXPECT_EQ(w.files.layout, BarnLayout::kOriginal);
  EXPECT_NE(w.files.path.find("jackal_helper/worlds/BARN/path_files/path_17.npy"), std::string::npos) << w.files.path;
  EXPECT_EQ(w.cylinders.size(), loadBarnWorld(kCsv, 17).cylinders.size());
}

class BarnHeights : public testing::MujocoTest {};

TEST_F(BarnHeights, CylindersAreOneMetreLongCentredOnTheFloorAndStillMapped) {
  Simulator s(testing::quietParams("barn:0"), 1);
  const mjModel* m = s.model();
  int cylinders = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    if (name == nullptr || !std::string(name).starts_with("cyl_")) continue;
    ++cylinders;
    EXPECT_NEAR(m->geom_pos[3 * g + 2], 0.0, 1e-12) << name;   // was 0.5: standing on the floor
    EXPECT_NEAR(m->geom_size[3 * g + 1], 0.5, 1e-12) << name;  // half length
  }
  EXPECT_EQ(cylinders, 209);
  // Half sunk, they still fill the map's height band: the first one's centre cell is occupied.
  const core::OccupancyGrid grid = worldOccupancyGrid(m, {});
  int cx, cy;
  grid.worldToCell(-0.075, 0.075, &cx, &cy);
  EXPECT_TRUE(grid.occupied(cx, cy));
  expectNoDataWarnings(s);
}

TEST_F(BarnHeights, ALengthAndHeightFromTheWorldFileAreKept) {
  const fs::path d = freshDir("heights");
  writeFile(d / "world_4.world", sdf(cylinderModel("c", "1 2 0.4 0 0 0")));
  writeFile(d / "path_files" / "path_4.npy", npy(1, "{'descr': '<i8', 'fortran_order': False, 'shape': (1, 2), }", bytesOf<std::int64_t>({15, 15})));
  SimParams p = testing::quietParams("barn:4");
  p.world.generator.barn_dir = d.string();
  Simulator s(p, 1);
  const int g = mj_name2id(s.model(), mjOBJ_GEOM, "cyl_0");
  ASSERT_GE(g, 0);
  EXPECT_NEAR(s.model()->geom_pos[3 * g + 2], 0.4, 1e-12);
  EXPECT_NEAR(s.model()->geom_size[3 * g + 1], 0.4, 1e-12);
}

TEST(BarnFiles, GazeboPosesComposeAndOtherShapesAreRefused) {
  const fs::path d = freshDir("sdf");
  // Model at (1, 2) turned 90 degrees, link 0.5 m ahead, collision 0.1 m up: (1, 2.5, 0.1).
  const std::string composed = "<model name='m'><static>true</static><pose>1 2 0 0 0 1.5707963267948966</pose>"
                               "<link name='l'><pose>0.5 0 0 0 0 0</pose><collision name='c'><pose>0 0 0.1 0 0 0</pose>"
                               "<geometry><cylinder><radius>0.2</radius><length>2</length></cylinder></geometry></collision></link></model>";
  const auto c = readGazeboCylinders(writeFile(d / "composed.world", sdf(composed)));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].x, 1.0, 1e-12);
  EXPECT_NEAR(c[0].y, 2.5, 1e-12);
  EXPECT_NEAR(c[0].z, 0.1, 1e-12);
  EXPECT_NEAR(c[0].radius, 0.2, 1e-12);
  EXPECT_NEAR(c[0].length, 2.0, 1e-12);

  auto errorFor = [&](const std::string& name, const std::string& text) {
    return errorOf([&] { readGazeboCylinders(writeFile(d / name, text)); });
  };
  const std::string box = "<model name='wall'><static>1</static><link name='l'><collision name='c'><geometry><box><size>1 1 1</size></box></geometry></collision></link></model>";
  EXPECT_NE(errorFor("box.world", sdf(box)).find("box.world: model 'wall': <box> is not supported"), std::string::npos);
  EXPECT_NE(errorFor("dyn.world", sdf(cylinderModel("mover", "0 0 0 0 0 0", ""))).find("model 'mover': not <static>"), std::string::npos);
  EXPECT_NE(errorFor("tilt.world", sdf(cylinderModel("t", "0 0 0 0.3 0 0"))).find("tilted"), std::string::npos);
  EXPECT_NE(errorFor("short.world", sdf(cylinderModel("s", "0 0 0"))).find("six numbers"), std::string::npos);
  EXPECT_NE(errorFor("empty.world", sdf("")).find("empty.world: no cylinder"), std::string::npos);
  EXPECT_NE(errorFor("junk.world", "<sdf><world>").find("junk.world: not a Gazebo world"), std::string::npos);
  EXPECT_NE(errorFor("urdf.world", "<robot/>").find("no <sdf><world>"), std::string::npos);
  EXPECT_NE(errorFor("inc.world", sdf("<include><uri>model://x</uri></include>")).find("<include>"), std::string::npos);
}

TEST(BarnFiles, NpyVersionsAndDtypesAreReadAndAnythingElseNamesTheFile) {
  const fs::path d = freshDir("npy");
  const std::string i8 = "{'descr': '<i8', 'fortran_order': False, 'shape': (2, 2), }";
  const auto a = readNpyPairs(writeFile(d / "v1.npy", npy(1, i8, bytesOf<std::int64_t>({1, -2, 3, 4}))));
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0][1], -2.0);
  EXPECT_EQ(a[1][0], 3.0);
  const auto b = readNpyPairs(writeFile(d / "v2.npy", npy(2, "{'descr': '<i4', 'fortran_order': False, 'shape': (1, 2), }", bytesOf<std::int32_t>({-7, 9}))));
  EXPECT_EQ(b[0][0], -7.0);
  const auto c = readNpyPairs(writeFile(d / "v3.npy", npy(3, "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 2), }", bytesOf<double>({0.25, 1e3}))));
  EXPECT_EQ(c[0][0], 0.25);
  EXPECT_EQ(c[0][1], 1e3);

  auto errorFor = [&](const std::string& name, const std::string& bytes) {
    const std::string e = errorOf([&] { readNpyPairs(writeFile(d / name, bytes)); });
    EXPECT_NE(e.find(name), std::string::npos) << e;
    return e;
  };
  const std::string four = bytesOf<std::int64_t>({1, 2, 3, 4});
  EXPECT_NE(errorFor("text.npy", "x,y\n1,2\n").find("no \\x93NUMPY magic"), std::string::npos);
  EXPECT_NE(errorFor("v4.npy", npy(4, i8, four)).find("version 4.0"), std::string::npos);
  EXPECT_NE(errorFor("big.npy", npy(1, "{'descr': '>i8', 'fortran_order': False, 'shape': (2, 2), }", four)).find("dtype '>i8'"), std::string::npos);
  EXPECT_NE(errorFor("f4.npy", npy(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", four)).find("dtype '<f4'"), std::string::npos);
  EXPECT_NE(errorFor("fortran.npy", npy(1, "{'descr': '<i8', 'fortran_order': True, 'shape': (2, 2), }", four)).find("fortran_order"), std::string::npos);
  EXPECT_NE(errorFor("flat.npy", npy(1, "{'descr': '<i8', 'fortran_order': False, 'shape': (4,), }", four)).find("shape (4,)"), std::string::npos);
  EXPECT_NE(errorFor("three.npy", npy(1, "{'descr': '<i8', 'fortran_order': False, 'shape': (1, 3), }", four)).find("expected (n, 2)"), std::string::npos);
  EXPECT_NE(errorFor("none.npy", npy(1, "{'descr': '<i8', 'fortran_order': False, 'shape': (0, 2), }", "")).find("n >= 1"), std::string::npos);
  EXPECT_NE(errorFor("short.npy", npy(1, i8, four.substr(0, 31))).find("31 data bytes, expected 32"), std::string::npos);
  EXPECT_NE(errorFor("long.npy", npy(1, i8, four + "x")).find("33 data bytes"), std::string::npos);
  EXPECT_NE(errorFor("cut.npy", npy(1, i8, four).substr(0, 40)).find("truncated .npy header"), std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(errorFor("nan.npy", npy(1, "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 2), }", bytesOf<double>({nan, 1.0}))).find("not finite"), std::string::npos);
}

TEST(BarnFiles, MissingFilesAndAGoalOffTheMapAreClearErrors) {
  const fs::path d = freshDir("errors");
  writeFile(d / "world_3.world", sdf(cylinderModel("c", "-1 6 0 0 0 0")));
  fs::create_directories(d / "path_files");
  WorldGenParams p;
  p.barn_dir = d.string();
  const std::string no_path = errorOf([&] { generateWorld("barn:3", p, "s.json"); });
  EXPECT_NE(no_path.find("s.json: world.file = \"barn:3\": " + (d / "path_files" / "path_3.npy").string() + " does not exist"), std::string::npos) << no_path;
  EXPECT_NE(no_path.find("BARN's world folder"), std::string::npos) << no_path;
  EXPECT_NE(errorOf([&] { generateWorld("barn:8", p, "s.json"); }).find("world_8.world does not exist"), std::string::npos);
  // A cell 1000 columns to the side: the goal end of the path is off the 40 x 40 m floor.
  writeFile(d / "path_files" / "path_3.npy", npy(1, "{'descr': '<i8', 'fortran_order': False, 'shape': (2, 2), }", bytesOf<std::int64_t>({10, 10, 1000, 29})));
  const std::string off = errorOf([&] { generateWorld("barn:3", p, "s.json"); });
  EXPECT_NE(off.find("path_3.npy: path point 2 at (145.4"), std::string::npos) << off;
  EXPECT_NE(off.find("is outside the map"), std::string::npos) << off;
  // A CSV path must end at BARN's goal.
  const fs::path csv = freshDir("csv");
  writeFile(csv / "world_5.csv", "x,y,radius\n-1,6,0.075\n");
  writeFile(csv / "path_5.csv", "x,y\n-2.25,3\n-2.25,30\n");
  p.barn_dir = csv.string();
  EXPECT_NE(errorOf([&] { generateWorld("barn:5", p, "s.json"); }).find("path_5.csv: the path ends at (-2.25, 30), not at BARN's goal"), std::string::npos);
  const std::string shipped = errorOf([] { generateWorld("barn:204", {}, "s.json"); });
  EXPECT_NE(shipped.find("world_204.csv does not exist"), std::string::npos) << shipped;
  EXPECT_NE(shipped.find("0-199 only"), std::string::npos) << shipped;
  p.barn_dir = "/nonexistent";
  EXPECT_NE(errorOf([&] { generateWorld("barn:3", p, "s.json"); }).find("barn_dir /nonexistent is not a folder"), std::string::npos);
}

}  // namespace
}  // namespace carbench::sim
