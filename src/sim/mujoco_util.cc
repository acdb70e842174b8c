#include "sim/mujoco_util.h"

#include <cstring>
#include <filesystem>
#include <mutex>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/error.h"
#include "core/files.h"

namespace carbench::sim {
namespace {

thread_local std::vector<std::string> t_warnings;

void onWarning(const char* msg) {
  t_warnings.emplace_back(msg);
  spdlog::warn("MuJoCo: {}", msg);
}

std::string describeLoadError(const char* error) {
  std::string e(error);
  while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
  return e.empty() ? "unknown MuJoCo load error" : e;
}

}  // namespace

void installMujocoWarningHandler() {
  static std::once_flag once;
  std::call_once(once, [] { mju_user_warning = onWarning; });
}

std::vector<std::string> takeMujocoWarnings() {
  std::vector<std::string> out;
  out.swap(t_warnings);
  return out;
}

std::vector<std::string> dataWarnings(const mjData* d) {
  std::vector<std::string> out;
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d->warning[i].number > 0) {
      out.push_back(fmt::format("{} (x{})", mju_warningText(i, d->warning[i].lastinfo), d->warning[i].number));
    }
  }
  return out;
}

ModelPtr loadModelFromString(const std::string& xml, const std::string& virtual_path,
                             const std::string& display_name) {
  installMujocoWarningHandler();
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string file = std::filesystem::path(virtual_path).filename().string();
  if (mj_makeEmptyFileVFS(vfs.get(), file.c_str(), static_cast<int>(xml.size())) != 0) {
    throw core::ConfigError(fmt::format("{}: cannot create in-memory model file", display_name));
  }
  const int index = mj_findFileVFS(vfs.get(), file.c_str());
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(virtual_path.c_str(), vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw core::ConfigError(fmt::format("{}: {}", display_name, describeLoadError(error)));
  return ModelPtr(m);
}

ModelPtr loadModelFile(const std::string& path) {
  installMujocoWarningHandler();
  if (!core::isFile(path)) throw core::ConfigError(fmt::format("{}: no such file", path));
  char error[1024] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (m == nullptr) throw core::ConfigError(fmt::format("{}: {}", path, describeLoadError(error)));
  return ModelPtr(m);
}

int requireId(const mjModel* m, mjtObj type, const char* name, const std::string& context) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw core::ConfigError(fmt::format("{}: the model has no {} named '{}'", context, mju_type2Str(type), name));
  return id;
}

}  // namespace carbench::sim
