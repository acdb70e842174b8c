// map_server files: a grid written as YAML + PGM reads back cell for cell; hand-written
// PGMs (P2, P5, negate) follow map_server's trinary thresholds; bad files name the problem.
#include "core/map_io.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "support/config_error.h"

namespace carbench::core {
namespace {

namespace fs = std::filesystem;

class MapIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("carbench_map_io_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
  }
  fs::path dir_;
};

TEST_F(MapIoTest, RoundTrip) {
  OccupancyGrid g(7, 4, 0.1, Pose2{-1.5, 2.0, 0.0});
  g.at(0, 0) = OccupancyGrid::kOccupied;
  g.at(6, 3) = OccupancyGrid::kOccupied;
  g.at(3, 1) = OccupancyGrid::kFree;
  g.at(2, 2) = OccupancyGrid::kFree;
  writeMapYaml(g, file("m"));
  EXPECT_FALSE(fs::exists(file("m.pgm.tmp")));
  MapFileInfo info;
  const OccupancyGrid r = readMapYaml(file("m.yaml"), &info);
  EXPECT_EQ(info.image, "m.pgm");
  ASSERT_EQ(r.width, 7);
  ASSERT_EQ(r.height, 4);
  EXPECT_DOUBLE_EQ(r.resolution, 0.1);
  EXPECT_DOUBLE_EQ(r.origin.x, -1.5);
  EXPECT_DOUBLE_EQ(r.origin.y, 2.0);
  EXPECT_EQ(r.data, g.data);
}

TEST_F(MapIoTest, AsciiPgmTopRowIsLargestY) {
  // 3 x 2, top row: black (occupied), white (free), grey (unknown); bottom row white.
  write("a.pgm", "P2\n# comment\n3 2\n255\n0 255 205\n255 255 255\n");
  write("a.yaml", "image: a.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                  "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const OccupancyGrid g = readMapYaml(file("a.yaml"));
  EXPECT_EQ(g.at(0, 1), OccupancyGrid::kOccupied);
  EXPECT_EQ(g.at(1, 1), OccupancyGrid::kFree);
  EXPECT_EQ(g.at(2, 1), OccupancyGrid::kUnknown);
  EXPECT_EQ(g.at(0, 0), OccupancyGrid::kFree);
  int cx, cy;
  g.worldToCell(0.25, 0.75, &cx, &cy);
  EXPECT_EQ(cx, 0);
  EXPECT_EQ(cy, 1);
}

TEST_F(MapIoTest, NegateInvertsPixels) {
  write("n.pgm", std::string("P5\n2 1\n255\n") + '\xff' + '\x00');
  write("n.yaml", "image: n.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 1\n");
  const OccupancyGrid g = readMapYaml(file("n.yaml"));
  EXPECT_EQ(g.at(0, 0), OccupancyGrid::kOccupied);
  EXPECT_EQ(g.at(1, 0), OccupancyGrid::kFree);
}

TEST_F(MapIoTest, PngImage) {
  const unsigned char px[2] = {0, 254};
  writePng(file("p.png"), 2, 1, 1, px);
  write("p.yaml", "image: p.png\nresolution: 0.05\norigin: [0, 0, 0]\n");
  const OccupancyGrid g = readMapYaml(file("p.yaml"));
  EXPECT_EQ(g.at(0, 0), OccupancyGrid::kOccupied);
  EXPECT_EQ(g.at(1, 0), OccupancyGrid::kFree);
}

void expectError(const std::string& yaml, const std::string& fragment) {
  const std::string e = test_support::errorOf([&] { readMapYaml(yaml); });
  EXPECT_NE(e.find(fragment), std::string::npos) << yaml << ": " << e;
}

TEST_F(MapIoTest, BadInputNamesTheProblem) {
  expectError(file("missing.yaml"), "cannot open");
  write("noimg.yaml", "image: nothere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  expectError(file("noimg.yaml"), "nothere.pgm");
  write("nores.yaml", "image: x.pgm\norigin: [0, 0, 0]\n");
  expectError(file("nores.yaml"), "'resolution'");
  write("neg.yaml", "image: x.pgm\nresolution: -1\norigin: [0, 0, 0]\n");
  expectError(file("neg.yaml"), "'resolution'");
  write("orig.yaml", "image: x.pgm\nresolution: 0.05\norigin: [0, 0]\n");
  expectError(file("orig.yaml"), "'origin'");
  write("bad.pgm", "P6\n1 1\n255\nxxx");
  write("bad.yaml", "image: bad.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  expectError(file("bad.yaml"), "not a PGM");
  write("short.pgm", "P5\n10 10\n255\nabc");
  write("short.yaml", "image: short.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  expectError(file("short.yaml"), "truncated");
  write("syntax.yaml", "image: [unclosed\n");
  expectError(file("syntax.yaml"), "syntax.yaml");
}

// Headers that ask for more than a map may hold are refused before anything is allocated; numbers
// past an int and a NaN origin are errors, not exceptions of another kind (fuzzer findings).
TEST_F(MapIoTest, HostileHeadersAreConfigErrors) {
  auto expectImageError = [this](const std::string& image, const std::string& fragment) {
    write("h.img.pgm", image);
    write("h.yaml", "image: h.img.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
    expectError(file("h.yaml"), fragment);
  };
  expectImageError("P5\n100000 100000\n255\n", "more than the 100000000 cells a map may hold");
  expectImageError("P2\n20000 20000\n255\n0 0 0", "more than the 100000000 cells");
  expectImageError("P5\n99999999999999999999 1\n255\n", "PGM width 99999999999999999999 is too large");
  expectImageError("P5\n2 1\n4294967296\n", "PGM maxval 4294967296 is too large");
  write("ok.pgm", "P2\n1 1\n255\n0");
  write("nan.yaml", "image: ok.pgm\nresolution: 0.05\norigin: [.nan, 0, 0]\n");
  expectError(file("nan.yaml"), "three finite numbers");
}

}  // namespace
}  // namespace carbench::core
