#include "sim/urdf_import.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <tinyxml2.h>
#include <unistd.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "core/error.h"
#include "core/files.h"

namespace carbench::sim {
namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d toIso(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

std::string posQuat(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return fmt::format(R"(pos="{:.6g} {:.6g} {:.6g}" quat="{:.9g} {:.9g} {:.9g} {:.9g}")", t.translation().x(), t.translation().y(),
                     t.translation().z(), q.w(), q.x(), q.y(), q.z());
}

struct GazeboLink {
  double mu1 = -1, mu2 = -1, kp = -1, kd = -1;
};

struct GazeboTags {
  std::map<std::string, GazeboLink> links;
  double wheel_separation = -1, wheel_diameter = -1;
};

double childNumber(const tinyxml2::XMLElement* e, const char* name) {
  const tinyxml2::XMLElement* c = e->FirstChildElement(name);
  if (c == nullptr || c->GetText() == nullptr) return -1;
  return std::atof(c->GetText());
}

GazeboTags readGazeboTags(const std::string& file) {
  GazeboTags tags;
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS) return tags;
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return tags;
  for (const auto* g = robot->FirstChildElement("gazebo"); g != nullptr; g = g->NextSiblingElement("gazebo")) {
    if (const char* ref = g->Attribute("reference")) {
      GazeboLink& l = tags.links[ref];
      l.mu1 = childNumber(g, "mu1");
      l.mu2 = childNumber(g, "mu2");
      l.kp = childNumber(g, "kp");
      l.kd = childNumber(g, "kd");
    }
    for (const auto* p = g->FirstChildElement("plugin"); p != nullptr; p = p->NextSiblingElement("plugin")) {
      for (const char* k : {"wheelSeparation", "wheel_separation"}) {
        if (double v = childNumber(p, k); v > 0) tags.wheel_separation = v;
      }
      for (const char* k : {"wheelDiameter", "wheel_diameter"}) {
        if (double v = childNumber(p, k); v > 0) tags.wheel_diameter = v;
      }
    }
  }
  return tags;
}

// package://PKG/rest, file:///abs, or a path relative to the URDF.
fs::path resolveMesh(const std::string& uri, const fs::path& urdf_dir, std::vector<std::string>* tried) {
  if (uri.rfind("file://", 0) == 0) {
    tried->push_back(uri.substr(7));
    return uri.substr(7);
  }
  if (uri.rfind("package://", 0) == 0) {
    const std::string rest = uri.substr(10);
    const auto slash = rest.find('/');
    const std::string pkg = rest.substr(0, slash);
    const std::string inside = slash == std::string::npos ? "" : rest.substr(slash + 1);
    // The package root is the URDF's folder or one of its parents (named PKG, or any).
    for (fs::path d = fs::absolute(urdf_dir); !d.empty(); d = d.parent_path()) {
      for (const fs::path& cand : {d / inside, d / pkg / inside}) {
        tried->push_back(cand.string());
        if (core::isFile(cand)) return cand;
      }
      if (d == d.parent_path()) break;
    }
    return {};
  }
  const fs::path p = fs::path(uri).is_absolute() ? fs::path(uri) : urdf_dir / uri;
  tried->push_back(p.string());
  return p;
}

// Up axis of a COLLADA file ("Y_UP", "Z_UP", "X_UP"; Y_UP when absent, as the format says).
std::string colladaUpAxis(const fs::path& file) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.string().c_str()) != tinyxml2::XML_SUCCESS) return "Y_UP";
  const auto* root = doc.FirstChildElement("COLLADA");
  const auto* asset = root != nullptr ? root->FirstChildElement("asset") : nullptr;
  const auto* up = asset != nullptr ? asset->FirstChildElement("up_axis") : nullptr;
  return up != nullptr && up->GetText() != nullptr ? up->GetText() : "Y_UP";
}

// Converts any mesh assimp reads into a binary STL (vertices in metres, z up for COLLADA).
void convertToStl(const fs::path& in, const fs::path& out, const std::string& where) {
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);  // applied below
  const aiScene* scene =
      importer.ReadFile(in.string(), aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mNumMeshes == 0) {
    throw core::ConfigError(fmt::format("{}: mesh {} cannot be read: {}", where, in.string(), importer.GetErrorString()));
  }
  Eigen::Matrix3d up = Eigen::Matrix3d::Identity();
  std::string ext = in.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == ".dae") {
    const std::string axis = colladaUpAxis(in);
    if (axis == "Y_UP") up << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // y -> z
    if (axis == "X_UP") up << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // x -> z
  }
  std::vector<std::array<Eigen::Vector3f, 3>> tris;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* mesh = scene->mMeshes[mi];
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      std::array<Eigen::Vector3f, 3> t;
      for (int k = 0; k < 3; ++k) {
        const aiVector3D& v = mesh->mVertices[face.mIndices[k]];
        t[static_cast<std::size_t>(k)] = (up * Eigen::Vector3d(v.x, v.y, v.z)).cast<float>();
      }
      tris.push_back(t);
    }
  }
  if (tris.empty()) throw core::ConfigError(fmt::format("{}: mesh {} has no triangles", where, in.string()));
  std::string data(80, '\0');
  const std::string head = "carbench: converted from " + in.filename().string();
  std::memcpy(data.data(), head.data(), std::min<std::size_t>(head.size(), 79));
  auto put = [&data](const void* p, std::size_t n) { data.append(static_cast<const char*>(p), n); };
  const auto count = static_cast<std::uint32_t>(tris.size());
  put(&count, 4);
  for (const auto& t : tris) {
    const Eigen::Vector3f n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
    put(n.data(), 12);
    for (const auto& v : t) put(v.data(), 12);
    const std::uint16_t attr = 0;
    put(&attr, 2);
  }
  // Unique per process and thread: parallel runs may convert the same mesh into the same cache.
  const fs::path tmp = fmt::format("{}.{}.{}.tmp", out.string(), ::getpid(), std::hash<std::thread::id>{}(std::this_thread::get_id()));
  {
    std::ofstream f(tmp, std::ios::binary);
    f.write(data.data(), static_cast<std::streamsize>(data.size()));
    if (!f) throw core::ConfigError(fmt::format("{}: cannot write {}", where, out.string()));
  }
  fs::rename(tmp, out);
}

struct Builder {
  std::string file;
  fs::path urdf_dir;
  const CarParams& car;
  const UrdfImportOptions& opt;
  urdf::ModelInterfaceSharedPtr model;
  GazeboTags gazebo;
  std::string left_link, right_link, lidar_link, imu_link;
  double mu = 0, stiffness = 0, damping = 0;
  std::string assets;
  int mesh_count = 0;
  std::map<std::string, std::string> mesh_names;  // resolved source path -> asset name
  UrdfCar* out;

  std::string geomFor(const urdf::Collision& c, const std::string& link, int index, bool wheel) {
    const std::string where = fmt::format("{}: link {} collision {}", file, link, index);
    std::string shape;
    const urdf::Geometry& g = *c.geometry;
    switch (g.type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(g);
        shape = fmt::format(R"(type="box" size="{:.6g} {:.6g} {:.6g}")", b.dim.x / 2, b.dim.y / 2, b.dim.z / 2);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cy = static_cast<const urdf::Cylinder&>(g);
        shape = fmt::format(R"(type="cylinder" size="{:.6g} {:.6g}")", cy.radius, cy.length / 2);
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(g);
        shape = fmt::format(R"(type="sphere" size="{:.6g}")", s.radius);
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(g);
        std::vector<std::string> tried;
        const fs::path src = resolveMesh(m.filename, urdf_dir, &tried);
        if (src.empty() || !core::isFile(src)) {
          throw core::ConfigError(fmt::format("{}: mesh filename=\"{}\" not found (looked in {})", where, m.filename,
                                              fmt::join(tried, ", ")));
        }
        std::string& name = mesh_names[src.string()];
        if (name.empty()) {
          name = fmt::format("mesh_{}", mesh_count++);
          const fs::path dir = opt.mesh_dir.empty() ? fs::temp_directory_path() / "carbench_urdf_meshes" : fs::path(opt.mesh_dir);
          core::createFolder(dir.string(), "mesh folder");
          const fs::path stl = dir / (out->name + "_" + src.stem().string() + "_" + name + ".stl");
          convertToStl(src, stl, where);
          out->meshes.push_back(stl.string());
          const std::string ref = opt.model_dir.empty() ? fs::absolute(stl).string()
                                                        : fs::relative(fs::absolute(stl), fs::absolute(opt.model_dir)).string();
          assets += fmt::format(R"(    <mesh name="{}" file="{}" scale="{:.6g} {:.6g} {:.6g}"/>
)",
                                name, ref, m.scale.x, m.scale.y, m.scale.z);
        }
        shape = fmt::format(R"(type="mesh" mesh="{}")", name);
        break;
      }
    }
    const std::string contact =
        wheel ? fmt::format(R"(condim="6" friction="{:.6g} {:.6g} {:.6g}" priority="1" solmix="1000" solref="{:.6g} {:.6g}")", mu,
                            car.tyre.torsional_m, car.tyre.rolling_m, -stiffness, -damping)
              : std::string(R"(condim="1" priority="4" friction="0 0 0")");
    return fmt::format(R"(<geom name="{}_{}" {} {} group="1" rgba="{}" {}/>)", link, index, shape, posQuat(toIso(c.origin)),
                       wheel ? "0.1 0.1 0.1 1" : "0.3 0.5 0.8 1", contact);
  }

  void body(const urdf::Link& link, const urdf::Joint* joint, const Eigen::Isometry3d& to_root, int depth, std::string* xml) {
    const std::string ind(static_cast<std::size_t>(2 * depth + 4), ' ');
    const bool root = joint == nullptr;
    const bool left = link.name == left_link, right = link.name == right_link;
    if (root) {
      *xml += fmt::format("{}<body name=\"base_link\" pos=\"0 0 {:.6g}\">\n{}  <freejoint name=\"root\"/>\n", ind, rootHeight(), ind);
    } else {
      *xml += fmt::format("{}<body name=\"{}\" {}>\n", ind, left ? "wheel_left" : right ? "wheel_right" : "urdf_" + link.name,
                          posQuat(toIso(joint->parent_to_joint_origin_transform)));
      Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
      switch (joint->type) {
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::REVOLUTE: {
          std::string name = "urdf_" + joint->name;
          std::string extra;
          if (left || right) {
            name = left ? "wheel_left" : "wheel_right";
            // carbench's wheels turn forward for a positive angle: the axis must point left (+y).
            if ((to_root.linear() * axis).y() < 0) {
              axis = -axis;
              out->notes.push_back(fmt::format("joint {}: axis flipped so that positive turns the wheel forward", joint->name));
            }
            extra = fmt::format(R"( damping="{:.6g}" armature="{:.6g}")", car.motor.joint_damping, car.motor.armature_kgm2);
          } else if (joint->type == urdf::Joint::REVOLUTE && joint->limits) {
            extra = fmt::format(R"( range="{:.6g} {:.6g}")", joint->limits->lower, joint->limits->upper);
          }
          *xml += fmt::format("{}  <joint name=\"{}\" type=\"hinge\" axis=\"{:.6g} {:.6g} {:.6g}\"{}/>\n", ind, name, axis.x(), axis.y(),
                              axis.z(), extra);
          break;
        }
        case urdf::Joint::PRISMATIC:
          *xml += fmt::format("{}  <joint name=\"urdf_{}\" type=\"slide\" axis=\"{:.6g} {:.6g} {:.6g}\"/>\n", ind, joint->name,
                              axis.x(), axis.y(), axis.z());
          break;
        case urdf::Joint::FIXED:
          break;
        default:
          out->notes.push_back(fmt::format("joint {}: floating / planar joints are imported as fixed", joint->name));
      }
    }
    if (link.inertial && link.inertial->mass > 0) {
      const auto& in = *link.inertial;
      // MJCF takes a full inertia only in the body frame: rotate the URDF's (given in the
      // inertial origin's frame) into it.
      const Eigen::Isometry3d o = toIso(in.origin);
      Eigen::Matrix3d inertia;
      inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Eigen::Matrix3d rotated = o.linear() * inertia * o.linear().transpose();
      *xml += fmt::format("{}  <inertial pos=\"{:.6g} {:.6g} {:.6g}\" mass=\"{:.6g}\" fullinertia=\"{:.6g} {:.6g} {:.6g} {:.6g} {:.6g} {:.6g}\"/>\n",
                          ind, o.translation().x(), o.translation().y(), o.translation().z(), in.mass, rotated(0, 0), rotated(1, 1),
                          rotated(2, 2), rotated(0, 1), rotated(0, 2), rotated(1, 2));
      out->mass_kg += in.mass;
    } else {
      // No inertial: a negligible one, so that collision geoms do not add mass by density.
      *xml += fmt::format("{}  <inertial pos=\"0 0 0\" mass=\"1e-4\" diaginertia=\"1e-8 1e-8 1e-8\"/>\n", ind);
    }
    int index = 0;
    for (const auto& c : link.collision_array) {
      if (c && c->geometry) *xml += ind + "  " + geomFor(*c, link.name, index++, left || right) + "\n";
    }
    if (link.name == lidar_link) *xml += ind + "  <site name=\"lidar\" size=\"0.008\" rgba=\"0.9 0.2 0.2 1\" group=\"1\"/>\n";
    if (link.name == imu_link) {
      *xml += ind + "  <site name=\"imu\" size=\"0.008\" rgba=\"0.2 0.9 0.2 1\" group=\"1\"/>\n";
      *xml += ind + "  <site name=\"jp61\" size=\"0.008\" rgba=\"0.9 0.9 0.2 1\" group=\"1\"/>\n";
    }
    if (root) {
      const SensorMounts m;
      if (lidar_link.empty()) *xml += fmt::format("{}  <site name=\"lidar\" pos=\"{} {} {}\" size=\"0.008\" group=\"1\"/>\n", ind, m.lidar.x_m, m.lidar.y_m, m.lidar.z_m);
      if (imu_link.empty()) {
        *xml += fmt::format("{}  <site name=\"imu\" pos=\"{} {} {}\" size=\"0.008\" group=\"1\"/>\n", ind, m.imu.x_m, m.imu.y_m, m.imu.z_m);
        *xml += fmt::format("{}  <site name=\"jp61\" pos=\"{} {} {}\" size=\"0.008\" group=\"1\"/>\n", ind, m.jp61.x_m, m.jp61.y_m, m.jp61.z_m);
      }
    }
    for (const auto& j : link.child_joints) {
      const auto child = model->getLink(j->child_link_name);
      if (child) body(*child, j.get(), to_root * toIso(j->parent_to_joint_origin_transform), depth + 1, xml);
    }
    *xml += ind + "</body>\n";
  }

  double root_height = 0.0;
  double rootHeight() const { return root_height; }
};

// Pose of a link in the root link's frame.
bool linkToRoot(const urdf::ModelInterface& m, const std::string& name, Eigen::Isometry3d* t) {
  *t = Eigen::Isometry3d::Identity();
  auto link = m.getLink(name);
  if (!link) return false;
  while (link->getParent()) {
    *t = toIso(link->parent_joint->parent_to_joint_origin_transform) * *t;
    link = link->getParent();
  }
  return true;
}

double wheelRadius(const urdf::Link& l) {
  for (const auto& c : l.collision_array) {
    if (!c || !c->geometry) continue;
    if (c->geometry->type == urdf::Geometry::CYLINDER) return static_cast<const urdf::Cylinder&>(*c->geometry).radius;
    if (c->geometry->type == urdf::Geometry::SPHERE) return static_cast<const urdf::Sphere&>(*c->geometry).radius;
  }
  return -1;
}

// The child link of a drive-wheel joint; the joint must exist and rotate.
std::string wheelLink(const urdf::ModelInterface& model, const std::string& file, const std::string& joint_name,
                      const char* which) {
  const auto j = model.getJoint(joint_name);
  if (!j) {
    std::vector<std::string> names;
    for (const auto& [n, jj] : model.joints_) {
      if (jj->type == urdf::Joint::CONTINUOUS || jj->type == urdf::Joint::REVOLUTE) names.push_back(n);
    }
    throw core::ConfigError(fmt::format("{}: joint \"{}\" ({} drive wheel) not found; rotating joints in the file: {}", file,
                                        joint_name, which, names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "))));
  }
  if (j->type != urdf::Joint::CONTINUOUS && j->type != urdf::Joint::REVOLUTE) {
    throw core::ConfigError(fmt::format("{}: joint \"{}\" ({} drive wheel) must be continuous or revolute", file, joint_name, which));
  }
  return j->child_link_name;
}

// The first of `candidates` that the model has, or "".
std::string firstLink(const urdf::ModelInterface& model, const std::vector<std::string>& candidates) {
  for (const auto& n : candidates) {
    if (model.getLink(n)) return n;
  }
  return "";
}

// Wheel radius and track from the wheel links (or the diff-drive plugin), and the root height
// that puts the wheels on the floor.
void wheelGeometry(Builder& b, UrdfCar& out) {
  Eigen::Isometry3d tl, tr;
  linkToRoot(*b.model, b.left_link, &tl);
  linkToRoot(*b.model, b.right_link, &tr);
  const double r_left = wheelRadius(*b.model->getLink(b.left_link)), r_right = wheelRadius(*b.model->getLink(b.right_link));
  if (r_left <= 0 || r_right <= 0) {
    throw core::ConfigError(fmt::format("{}: link \"{}\": a drive wheel needs a cylinder or sphere collision (its radius is the wheel radius)",
                                        b.file, r_left <= 0 ? b.left_link : b.right_link));
  }
  out.wheel_radius_m = 0.5 * (r_left + r_right);
  out.track_m = std::abs(tl.translation().y() - tr.translation().y());
  if (b.gazebo.wheel_diameter > 0) {
    out.notes.push_back(fmt::format("plugin wheelDiameter {} m (collision radius {} m)", b.gazebo.wheel_diameter, out.wheel_radius_m));
    out.wheel_radius_m = b.gazebo.wheel_diameter / 2;
  }
  if (b.gazebo.wheel_separation > 0) {
    out.notes.push_back(fmt::format("plugin wheelSeparation {} m (joint origins {} m)", b.gazebo.wheel_separation, out.track_m));
    out.track_m = b.gazebo.wheel_separation;
  }
  // The root sits so that the wheels touch the floor.
  b.root_height = r_left - 0.5 * (tl.translation().z() + tr.translation().z()) + 0.0005;
}

// The tyre contact: the car's, or the wheel links' Gazebo tags scaled by a quarter of the
// total mass.
void tyreContact(Builder& b, const CarParams& car, UrdfCar& out) {
  double mass = 0;
  for (const auto& [n, l] : b.model->links_) {
    if (l->inertial) mass += l->inertial->mass;
  }
  const double m_eff = std::max(1e-3, mass / 4);
  b.mu = car.tyre.mu;
  b.stiffness = car.tyre.stiffness;
  b.damping = car.tyre.damping;
  auto it = b.gazebo.links.find(b.left_link);
  if (it == b.gazebo.links.end()) it = b.gazebo.links.find(b.right_link);
  if (it != b.gazebo.links.end()) {
    const GazeboLink& g = it->second;
    if (g.mu1 >= 0 || g.mu2 >= 0) b.mu = std::min(g.mu1 >= 0 ? g.mu1 : 1e9, g.mu2 >= 0 ? g.mu2 : 1e9);
    if (g.kp > 0) b.stiffness = std::clamp(g.kp / m_eff, 10.0, 1e7);
    if (g.kd >= 0) b.damping = std::clamp(g.kd / m_eff, 0.0, 1e5);
    out.notes.push_back(fmt::format("gazebo {}: mu1 {} mu2 {} kp {} kd {} -> mu {} solref ({}, {}) with m_eff {:.3f} kg", it->first,
                                    g.mu1, g.mu2, g.kp, g.kd, b.mu, -b.stiffness, -b.damping, m_eff));
  }
  out.tyre_mu = b.mu;
  out.tyre_stiffness = b.stiffness;
  out.tyre_damping = b.damping;
}

// The MJCF document around the bodies: assets, motors at the car's torque limit, sensors.
std::string carDocument(const std::string& file, const UrdfCar& out, const std::string& assets, const std::string& bodies,
                        const CarParams& car) {
  return fmt::format(R"(<!-- Generated by carbench import-urdf from {} (robot "{}"): wheel radius {:.4f} m, track {:.4f} m, {:.3f} kg. -->
<mujoco model="{}">
  <compiler angle="radian" autolimits="true"/>
{}  <worldbody>
{}  </worldbody>
  <actuator>
    <motor name="motor_left" joint="wheel_left" ctrlrange="{:.6g} {:.6g}"/>
    <motor name="motor_right" joint="wheel_right" ctrlrange="{:.6g} {:.6g}"/>
  </actuator>
{}</mujoco>
)",
                     fs::path(file).filename().string(), out.name, out.wheel_radius_m, out.track_m, out.mass_kg, out.name,
                     assets.empty() ? "" : "  <asset>\n" + assets + "  </asset>\n", bodies, -car.motor.max_torque_nm,
                     car.motor.max_torque_nm, -car.motor.max_torque_nm, car.motor.max_torque_nm, kCarSensorsMjcf);
}

}  // namespace

UrdfCar importUrdf(const std::string& file, const CarParams& car, const UrdfImportOptions& opt) {
  if (!core::isFile(file)) throw core::ConfigError(fmt::format("{}: URDF file not found", file));
  UrdfCar out;
  Builder b{file, fs::path(file).parent_path(), car, opt, urdf::parseURDFFile(file), readGazeboTags(file), {}, {}, {}, {}, 0, 0, 0, {}, 0, {}, &out};
  if (!b.model) throw core::ConfigError(fmt::format("{}: not a valid URDF (urdfdom could not parse it)", file));
  out.name = b.model->getName();
  if (const std::string why = core::folderNameProblem(out.name); !why.empty()) {
    // The robot name names the model file and its meshes: "../../X" or "/abs" must not escape.
    throw core::ConfigError(fmt::format("{}: <robot name=\"{}\"> {}", file, out.name, why));
  }
  b.left_link = wheelLink(*b.model, file, opt.left_wheel_joint, "left");
  b.right_link = wheelLink(*b.model, file, opt.right_wheel_joint, "right");
  b.lidar_link = firstLink(*b.model, opt.lidar_links);
  b.imu_link = firstLink(*b.model, opt.imu_links);
  if (b.lidar_link.empty()) out.notes.push_back("no lidar link found: site lidar at carbench's default mount");
  if (b.imu_link.empty()) out.notes.push_back("no IMU link found: sites imu, jp61 at carbench's default mounts");
  wheelGeometry(b, out);
  tyreContact(b, car, out);

  std::string bodies;
  b.body(*b.model->getRoot(), nullptr, Eigen::Isometry3d::Identity(), 0, &bodies);
  out.mjcf = carDocument(file, out, b.assets, bodies, car);
  return out;
}

}  // namespace carbench::sim
