#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/angles.h"
#include "core/error.h"
#include "slam/carmen.h"
#include "support/config_error.h"
#include "support/test_data.h"

namespace carbench::slam {
namespace {

std::string logPath(const std::string& name) { return test_support::sharedDataDir() + "/slam/laser_logs/" + name; }

TEST(Carmen, FirstLinesOfEachShippedLog) {
  struct Case {
    const char* file;
    int beams;
    bool has_odom;
  };
  for (const Case c : {Case{"intel.clf.xz", 180, true}, Case{"fr079.clf.xz", 360, true}, Case{"mit-csail.clf.xz", 361, false}}) {
    const std::string f = logPath(c.file);
    REQUIRE_DATA(f);
    const CarmenLog log = readCarmen(f, 400);
    ASSERT_FALSE(log.scans.empty()) << c.file;
    EXPECT_EQ(log.lines, 400);
    EXPECT_EQ(static_cast<int>(log.scans[0].scan.ranges.size()), c.beams) << c.file;
    EXPECT_EQ(!log.odom.empty(), c.has_odom) << c.file;
    EXPECT_NEAR(log.scans[0].scan.angle_min, -core::kPi / 2, 1e-12);
    EXPECT_NEAR(log.scans[0].scan.angle_max, core::kPi / 2, core::kPi / 180 + 1e-9);
    for (std::size_t i = 1; i < log.scans.size(); ++i) EXPECT_GE(log.scans[i].scan.stamp, log.scans[i - 1].scan.stamp);
  }
}

TEST(Carmen, ToleratesCommentsAndUnknownMessages) {
  const CarmenLog log = parseCarmen(
      "# comment\n\nPARAM robot_frontlaser_offset 0.0 host 0\nSYNC x\n"
      "ODOM 1 2 0.5 0.1 0.0 0 10.5 host 10.5\n"
      "FLASER 3 1.0 2.0 3.0 0 0 0 1 2 0.5 10.6 host 10.6\n",
      "mem.clf");
  ASSERT_EQ(log.odom.size(), 1u);
  ASSERT_EQ(log.scans.size(), 1u);
  EXPECT_EQ(log.skipped_lines, 4);
  EXPECT_DOUBLE_EQ(log.scans[0].odom.yaw, 0.5);
  EXPECT_DOUBLE_EQ(log.scans[0].scan.stamp, 10.6);
  EXPECT_DOUBLE_EQ(log.scans[0].logger_stamp, 10.6);
  EXPECT_FLOAT_EQ(log.scans[0].scan.ranges[2], 3.0f);
}

TEST(Carmen, NonFiniteRangeIsABrokenLineNamedWithItsNumber) {
  for (const char* bad : {"nan", "inf", "-inf"}) {
    const std::string text = std::string("ODOM 1 2 0.5 0.1 0.0 0 10.5 host 10.5\nFLASER 3 1.0 ") + bad + " 2.0 0 0 0 1 2 0.5 10.6 host 10.6\n";
    try {
      parseCarmen(text, "mem.clf");
      ADD_FAILURE() << bad << " accepted";
    } catch (const core::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("mem.clf:2:"), std::string::npos) << what;  // file and line
      EXPECT_NE(what.find("not finite"), std::string::npos) << what;
    }
  }
}

TEST(Carmen, LoggerStampIsTheLastFieldOrNan) {
  const CarmenLog log = parseCarmen("FLASER 2 1 2 0 0 0 0 0 0 100.5 host 0.25\nFLASER 2 1 2 0 0 0 0 0 0 101.5\n", "mem.clf");
  ASSERT_EQ(log.scans.size(), 2u);
  EXPECT_DOUBLE_EQ(log.scans[0].scan.stamp, 100.5);  // ipc_timestamp
  EXPECT_DOUBLE_EQ(log.scans[0].logger_stamp, 0.25);
  EXPECT_TRUE(std::isnan(log.scans[1].logger_stamp));
}

TEST(Carmen, ReadsGzipLogsAndNamesABrokenOne) {
  const std::string dir = ::testing::TempDir() + "/carmen_gz";
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir + "/log.clf");
    out << "FLASER 2 1.5 2.5 1 2 0.5 1 2 0.5 7.0 host 3.0\n";
  }
  ASSERT_EQ(std::system(("gzip -f '" + dir + "/log.clf'").c_str()), 0);
  const CarmenLog log = readCarmen(dir + "/log.clf.gz");
  ASSERT_EQ(log.scans.size(), 1u);
  EXPECT_FLOAT_EQ(log.scans[0].scan.ranges[1], 2.5f);
  EXPECT_DOUBLE_EQ(log.scans[0].laser_pose.yaw, 0.5);
  {
    std::ofstream out(dir + "/broken.clf.gz");
    out << "not gzip data\n";
  }
  const std::string e = test_support::errorOf([&] { readCarmen(dir + "/broken.clf.gz"); });
  EXPECT_NE(e.find("broken.clf.gz:1: gzip cannot decompress past this line"), std::string::npos) << e;
}

TEST(Carmen, MalformedLinesNameTheLine) {
  const auto expectError = [](const std::string& text, const std::string& needle) {
    const std::string e = test_support::errorOf([&] { parseCarmen(text, "bad.clf"); });
    EXPECT_NE(e.find(needle), std::string::npos) << text << ": " << e;
  };
  expectError("# ok\nODOM 1 2\n", "bad.clf:2");
  expectError("FLASER 3 1.0 2.0\n", "bad.clf:1");
  expectError("ODOM 0 0 0 0 0 0 1 h 1\nFLASER 2 1.0 abc 0 0 0 0 0 0 1 h 1\n", "bad.clf:2: range 2");
  expectError("FLASER -4 1 2 3\n", "positive beam count");
  expectError("FLASER 2 1 1 0 0 0 0 0\n", "bad.clf:1");
  EXPECT_THROW(readCarmen("/nonexistent.clf"), core::ConfigError);
}

}  // namespace
}  // namespace carbench::slam
