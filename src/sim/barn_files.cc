#include "sim/barn_files.h"

#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <tinyxml2.h>

#include "core/error.h"
#include "core/files.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;
using tinyxml2::XMLElement;

// ---- CSV ----

// One CSV cell as a finite number; throws naming file and line.
double csvNumber(const std::string& cell, const std::string& file, int lineno) {
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (cell.empty() || end != cell.c_str() + cell.size() || !std::isfinite(v)) {
    throw core::ConfigError(fmt::format("{}: line {}: \"{}\" is not a number", file, lineno, cell));
  }
  return v;
}

std::vector<double> csvRow(const std::string& line, const std::string& file, int lineno) {
  std::vector<double> row;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = line.find(',', pos);
    row.push_back(csvNumber(line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos), file, lineno));
    if (comma == std::string::npos) return row;
    pos = comma + 1;
  }
}

std::vector<std::vector<double>> readCsv(const std::string& file, const std::string& expected_header, std::size_t columns) {
  std::ifstream in(file);
  if (!in) throw core::ConfigError(fmt::format("{}: cannot open file", file));
  std::string line;
  if (!std::getline(in, line)) throw core::ConfigError(fmt::format("{}: empty file (expected the header {})", file, expected_header));
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != expected_header) {
    throw core::ConfigError(fmt::format("{}: line 1: expected the header \"{}\", got \"{}\"", file, expected_header, line));
  }
  std::vector<std::vector<double>> rows;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    rows.push_back(csvRow(line, file, lineno));
    if (rows.back().size() != columns) {
      throw core::ConfigError(fmt::format("{}: line {}: expected {} values, got {}", file, lineno, columns, rows.back().size()));
    }
  }
  return rows;
}

// ---- Gazebo SDF ----

// A pose "x y z roll pitch yaw" with the rotation reduced to yaw (BARN's are all zero).
struct FlatPose {
  double x = 0.0, y = 0.0, z = 0.0, yaw = 0.0;
};

FlatPose compose(const FlatPose& a, const FlatPose& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.z + b.z, a.yaw + b.yaw};
}

std::string where(const std::string& file, const XMLElement* model) {
  const char* name = model->Attribute("name");
  return fmt::format("{}: model '{}'", file, name != nullptr ? name : "");
}

// The <pose> child of `e` (identity when absent). Only upright poses in the parent's frame.
FlatPose poseOf(const XMLElement* e, const std::string& what) {
  const XMLElement* p = e->FirstChildElement("pose");
  if (p == nullptr) return {};
  const char* frame = p->Attribute("frame");
  const char* relative = p->Attribute("relative_to");
  if ((frame != nullptr && *frame != '\0') || (relative != nullptr && *relative != '\0')) {
    throw core::ConfigError(fmt::format("{}: a <pose> relative to another frame is not supported", what));
  }
  std::istringstream in(p->GetText() != nullptr ? p->GetText() : "");
  double v[6];
  for (double& x : v) {
    if (!(in >> x) || !std::isfinite(x)) throw core::ConfigError(fmt::format("{}: <pose> needs six numbers: x y z roll pitch yaw", what));
  }
  if (std::abs(v[3]) > 1e-9 || std::abs(v[4]) > 1e-9) {
    throw core::ConfigError(fmt::format("{}: a tilted pose (roll {}, pitch {}) is not supported: BARN's cylinders stand upright", what, v[3], v[4]));
  }
  return {v[0], v[1], v[2], v[5]};
}

double positiveChild(const XMLElement* shape, const char* name, const std::string& what) {
  const XMLElement* e = shape->FirstChildElement(name);
  double v = 0.0;
  if (e == nullptr || e->QueryDoubleText(&v) != tinyxml2::XML_SUCCESS || !(v > 0) || !std::isfinite(v)) {
    throw core::ConfigError(fmt::format("{}: <cylinder> needs a positive <{}>", what, name));
  }
  return v;
}

// Appends the cylinders of one <link> (placed at `link` in the world); skips planes.
void addLinkCylinders(const XMLElement* link, const FlatPose& at, const std::string& what, std::vector<BarnCylinder>* out) {
  for (const XMLElement* col = link->FirstChildElement("collision"); col != nullptr; col = col->NextSiblingElement("collision")) {
    const XMLElement* geometry = col->FirstChildElement("geometry");
    const XMLElement* shape = geometry != nullptr ? geometry->FirstChildElement() : nullptr;
    if (shape == nullptr) throw core::ConfigError(fmt::format("{}: a <collision> without a <geometry>", what));
    const std::string kind = shape->Name();
    if (kind == "plane") continue;
    if (kind != "cylinder") {
      throw core::ConfigError(fmt::format("{}: <{}> is not supported (BARN's worlds are made of cylinders only)", what, kind));
    }
    const FlatPose p = compose(at, poseOf(col, what));
    out->push_back({p.x, p.y, positiveChild(shape, "radius", what), p.z, positiveChild(shape, "length", what)});
  }
}

void addModelCylinders(const XMLElement* model, const std::string& file, std::vector<BarnCylinder>* out) {
  const std::string what = where(file, model);
  const FlatPose at = poseOf(model, what);
  std::vector<BarnCylinder> found;
  for (const XMLElement* l = model->FirstChildElement("link"); l != nullptr; l = l->NextSiblingElement("link")) {
    addLinkCylinders(l, compose(at, poseOf(l, what)), what, &found);
  }
  const XMLElement* is_static = model->FirstChildElement("static");
  const std::string flag = is_static != nullptr && is_static->GetText() != nullptr ? is_static->GetText() : "0";
  if (!found.empty() && flag != "1" && flag != "true") {
    throw core::ConfigError(fmt::format("{}: not <static> (carbench's BARN worlds have static obstacles only)", what));
  }
  out->insert(out->end(), found.begin(), found.end());
}

// ---- NumPy .npy ----

std::string readBinary(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw core::ConfigError(fmt::format("{}: cannot open file", file));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::uint64_t littleEndian(const std::string& bytes, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

// The text after 'key': in a .npy header dict, up to the next ',' outside brackets, or "".
std::string headerValue(const std::string& header, const std::string& key) {
  std::size_t at = header.find("'" + key + "'");
  if (at == std::string::npos) at = header.find("\"" + key + "\"");
  if (at == std::string::npos) return "";
  at = header.find(':', at);
  if (at == std::string::npos) return "";
  std::string v;
  int depth = 0;
  for (std::size_t i = at + 1; i < header.size(); ++i) {
    const char c = header[i];
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if ((c == ',' && depth == 0) || c == '}') break;
    if (c != ' ' && c != '\'' && c != '"') v += c;
  }
  return v;
}

struct NpyHeader {
  std::string descr;
  std::size_t rows = 0;
  std::size_t data_at = 0;
};

NpyHeader parseNpyHeader(const std::string& bytes, const std::string& file) {
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) {
    throw core::ConfigError(fmt::format("{}: not a NumPy .npy file (no \\x93NUMPY magic)", file));
  }
  const int major = static_cast<unsigned char>(bytes[6]), minor = static_cast<unsigned char>(bytes[7]);
  if (major < 1 || major > 3 || minor != 0) {
    throw core::ConfigError(fmt::format("{}: .npy format version {}.{} (expected 1.0, 2.0 or 3.0)", file, major, minor));
  }
  const std::size_t len_bytes = major == 1 ? 2 : 4;
  if (bytes.size() < 8 + len_bytes) throw core::ConfigError(fmt::format("{}: truncated .npy header", file));
  const std::size_t len = littleEndian(bytes, 8, static_cast<int>(len_bytes));
  if (bytes.size() < 8 + len_bytes + len) throw core::ConfigError(fmt::format("{}: truncated .npy header", file));
  const std::string header = bytes.substr(8 + len_bytes, len);
  NpyHeader h{headerValue(header, "descr"), 0, 8 + len_bytes + len};
  if (h.descr != "<i8" && h.descr != "<i4" && h.descr != "<f8") {
    throw core::ConfigError(fmt::format("{}: dtype '{}' (expected little-endian int64 '<i8', int32 '<i4' or float64 '<f8')", file, h.descr));
  }
  if (headerValue(header, "fortran_order") != "False") {
    throw core::ConfigError(fmt::format("{}: fortran_order is '{}' (expected False, C order)", file, headerValue(header, "fortran_order")));
  }
  const std::string shape = headerValue(header, "shape");
  char* end = nullptr;
  const unsigned long long rows = shape.size() > 1 && shape[0] == '(' ? std::strtoull(shape.c_str() + 1, &end, 10) : 0;
  if (end == nullptr || std::string(end) != ",2)" || rows < 1) {
    throw core::ConfigError(fmt::format("{}: shape {} (expected (n, 2) with n >= 1: one row per path cell)", file, shape.empty() ? "missing" : shape));
  }
  h.rows = rows;
  return h;
}

double npyValue(const std::string& bytes, std::size_t at, const std::string& descr) {
  if (descr == "<f8") return std::bit_cast<double>(littleEndian(bytes, at, 8));
  if (descr == "<i8") return static_cast<double>(static_cast<std::int64_t>(littleEndian(bytes, at, 8)));
  return static_cast<double>(static_cast<std::int32_t>(static_cast<std::uint32_t>(littleEndian(bytes, at, 4))));
}

// ---- layout ----

const char* layoutName(BarnLayout layout, bool checkout) {
  if (layout == BarnLayout::kCsv) return "a folder of BARN CSV files (world_N.csv, path_N.csv)";
  return checkout ? "a checkout of the-barn-challenge (jackal_helper/worlds/BARN)" : "BARN's world folder (world_N.world, path_files/)";
}

void checkEnds(const std::vector<core::Pose2>& path, const std::string& file) {
  auto check = [&](const core::Pose2& p, const core::Pose2& want, const char* what) {
    if (std::hypot(p.x - want.x, p.y - want.y) > 1e-3) {
      throw core::ConfigError(fmt::format("{}: the path {} at ({}, {}), not at BARN's {} ({}, {})", file,
                                          what[0] == 's' ? "starts" : "ends", p.x, p.y, what, want.x, want.y));
    }
  };
  check(path.front(), kBarnStart, "start");
  check(path.back(), kBarnGoal, "goal");
}

}  // namespace

std::vector<BarnCylinder> readBarnWorldCsv(const std::string& file) {
  std::vector<BarnCylinder> out;
  for (const auto& r : readCsv(file, "x,y,radius", 3)) out.push_back({r[0], r[1], r[2]});
  if (out.empty()) throw core::ConfigError(fmt::format("{}: no cylinders (only a header)", file));
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!(out[i].radius > 0)) throw core::ConfigError(fmt::format("{}: line {}: radius must be positive", file, i + 2));
  }
  return out;
}

std::vector<core::Pose2> readBarnPathCsv(const std::string& file) {
  std::vector<core::Pose2> out;
  for (const auto& r : readCsv(file, "x,y", 2)) out.push_back({r[0], r[1], 0.0});
  if (out.size() < 2) throw core::ConfigError(fmt::format("{}: a path needs at least two points, got {}", file, out.size()));
  return out;
}

std::vector<BarnCylinder> readGazeboCylinders(const std::string& file) {
  const std::string text = core::readTextFile(file, "world file");
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    throw core::ConfigError(fmt::format("{}: not a Gazebo world: {}", file, doc.ErrorStr()));
  }
  const XMLElement* sdf = doc.FirstChildElement("sdf");
  const XMLElement* world = sdf != nullptr ? sdf->FirstChildElement("world") : nullptr;
  if (world == nullptr) throw core::ConfigError(fmt::format("{}: not a Gazebo world (no <sdf><world>)", file));
  if (world->FirstChildElement("include") != nullptr) {
    throw core::ConfigError(fmt::format("{}: <include> of a model by URI is not supported (BARN's worlds define every model)", file));
  }
  std::vector<BarnCylinder> out;
  for (const XMLElement* m = world->FirstChildElement("model"); m != nullptr; m = m->NextSiblingElement("model")) {
    addModelCylinders(m, file, &out);
  }
  if (out.empty()) throw core::ConfigError(fmt::format("{}: no cylinder in any <model> (not a BARN world?)", file));
  return out;
}

std::vector<std::array<double, 2>> readNpyPairs(const std::string& file) {
  const std::string bytes = readBinary(file);
  const NpyHeader h = parseNpyHeader(bytes, file);
  const std::size_t item = h.descr == "<i4" ? 4 : 8;
  const std::size_t want = h.rows * 2 * item, got = bytes.size() - h.data_at;
  if (got != want) {
    throw core::ConfigError(fmt::format("{}: {} data bytes, expected {} for shape ({}, 2) of '{}'", file, got, want, h.rows, h.descr));
  }
  std::vector<std::array<double, 2>> out(h.rows);
  for (std::size_t i = 0; i < h.rows; ++i) {
    for (std::size_t k = 0; k < 2; ++k) {
      out[i][k] = npyValue(bytes, h.data_at + (2 * i + k) * item, h.descr);
      if (!std::isfinite(out[i][k])) throw core::ConfigError(fmt::format("{}: row {} is not finite", file, i));
    }
  }
  return out;
}

core::Pose2 barnCellToWorld(double cx, double cy) {
  // As run.py writes it: RADIUS = 0.075, r_shift = -RADIUS - (30 * RADIUS * 2), c_shift = RADIUS + 5.
  constexpr double kRadius = 0.075;
  constexpr double kRowShift = -kRadius - (30 * kRadius * 2), kColumnShift = kRadius + 5;
  return {cx * (kRadius * 2) + kRowShift, cy * (kRadius * 2) + kColumnShift, 0.0};
}

std::vector<core::Pose2> barnPathFromCells(const std::vector<std::array<double, 2>>& cells) {
  std::vector<core::Pose2> path{{kBarnStart.x, kBarnStart.y, 0.0}};
  for (const auto& c : cells) path.push_back(barnCellToWorld(c[0], c[1]));
  path.push_back({kBarnGoal.x, kBarnGoal.y, 0.0});
  return path;
}

double barnPathLength(const std::vector<core::Pose2>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double dx = path[i].x - path[i - 1].x, dy = path[i].y - path[i - 1].y;
    length += std::sqrt(dx * dx + dy * dy);
  }
  return length;
}

BarnFiles findBarnFiles(const std::string& dir, std::uint64_t index) {
  if (!core::isFolder(dir)) {
    throw core::ConfigError(fmt::format("barn_dir {} is not a folder (set world.generator.barn_dir or $CARBENCH_BARN_DIR to a folder of "
                                        "BARN CSV files, a checkout of the-barn-challenge or its jackal_helper/worlds/BARN)", dir));
  }
  const bool checkout = core::isFolder((fs::path(dir) / "jackal_helper" / "worlds" / "BARN").string());
  const fs::path folder = checkout ? fs::path(dir) / "jackal_helper" / "worlds" / "BARN" : fs::path(dir);
  BarnFiles f;
  f.layout = checkout || core::isFolder((folder / "path_files").string()) ? BarnLayout::kOriginal : BarnLayout::kCsv;
  if (f.layout == BarnLayout::kCsv) {
    f.world = (folder / fmt::format("world_{}.csv", index)).string();
    f.path = (folder / fmt::format("path_{}.csv", index)).string();
  } else {
    f.world = (folder / fmt::format("world_{}.world", index)).string();
    if (!core::isFile(f.world) && core::isFile(f.world + ".xz")) f.world += ".xz";
    f.path = (folder / "path_files" / fmt::format("path_{}.npy", index)).string();
  }
  for (const std::string& file : {f.world, f.path}) {
    if (core::isFile(file)) continue;
    const bool shipped_only = f.layout == BarnLayout::kCsv && index >= 200;
    throw core::ConfigError(fmt::format("{} does not exist (barn_dir {} read as {}{}; set world.generator.barn_dir or $CARBENCH_BARN_DIR)",
                                        file, dir, layoutName(f.layout, checkout),
                                        shipped_only ? "; carbench ships BARN's worlds 0-199 only, 200-299 are in a checkout of the-barn-challenge" : ""));
  }
  return f;
}

BarnWorld loadBarnWorld(const std::string& dir, std::uint64_t index) {
  BarnWorld w;
  w.files = findBarnFiles(dir, index);
  if (w.files.layout == BarnLayout::kCsv) {
    w.cylinders = readBarnWorldCsv(w.files.world);
    w.path = readBarnPathCsv(w.files.path);
    checkEnds(w.path, w.files.path);
  } else {
    w.cylinders = readGazeboCylinders(w.files.world);
    w.path = barnPathFromCells(readNpyPairs(w.files.path));
  }
  w.reference_length_m = barnPathLength(w.path);
  return w;
}

}  // namespace carbench::sim
