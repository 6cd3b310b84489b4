#include "simulator/mujoco_model.h"

#include <cstring>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace sgad {
namespace {

/// mjVFS is a ~2 MB struct: keep it on the heap, and always release its files.
struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};

const char* WarningName(int i) {
  switch (i) {
    case mjWARN_INERTIA: return "near-singular inertia";
    case mjWARN_CONTACTFULL: return "contact list full";
    case mjWARN_CNSTRFULL: return "constraint buffer full";
    case mjWARN_VGEOMFULL: return "visual geom buffer full";
    case mjWARN_BADQPOS: return "bad qpos";
    case mjWARN_BADQVEL: return "bad qvel";
    case mjWARN_BADQACC: return "bad qacc";
    case mjWARN_BADCTRL: return "bad ctrl";
    default: return "unknown warning";
  }
}

void LogMujocoWarning(const char* message) { spdlog::warn("MuJoCo: {}", message); }

/// RouteMujocoWarningsToLog, once per process (thread-safe through the static's guard).
void RouteOnce() {
  static const bool routed = (RouteMujocoWarningsToLog(), true);
  (void)routed;
}

}  // namespace

void RouteMujocoWarningsToLog() {
  if (mju_user_warning == nullptr) mju_user_warning = &LogMujocoWarning;
}

MjModelPtr LoadModelFromString(const std::string& xml, const std::string& name) {
  return LoadModelFromStrings(name, {{name, xml}});
}

MjModelPtr LoadModelFromStrings(const std::string& main,
                                const std::map<std::string, std::string>& files) {
  if (files.count(main) == 0) {
    throw std::runtime_error("LoadModelFromStrings: main file '" + main + "' is not in the set");
  }
  RouteOnce();
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  for (const auto& [name, text] : files) {
    const int rc = mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(text.size()));
    const int index = rc == 0 ? mj_findFileVFS(vfs.get(), name.c_str()) : -1;
    if (index < 0) {
      throw std::runtime_error("LoadModelFromStrings(" + main + "): cannot add VFS file '" + name +
                               "' (code " + std::to_string(rc) + ")");
    }
    std::memcpy(vfs->filedata[index], text.data(), text.size());
  }
  char error[1024] = "";
  MjModelPtr model(mj_loadXML(main.c_str(), vfs.get(), error, sizeof(error)));
  if (!model) throw std::runtime_error("MJCF '" + main + "' failed to compile: " + error);
  return model;
}

int ModelObjectId(const mjModel& model, mjtObj type, const std::string& name,
                  const std::string& what) {
  const int id = mj_name2id(&model, type, name.c_str());
  if (id < 0) throw std::logic_error(what + ": missing " + name);
  return id;
}

MjModelPtr LoadModelFromFile(const std::string& path) {
  RouteOnce();
  char error[1024] = "";
  MjModelPtr model(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
  if (!model) throw std::runtime_error("MJCF file '" + path + "' failed to compile: " + error);
  return model;
}

MjDataPtr MakeData(const mjModel& model) {
  MjDataPtr data(mj_makeData(&model));
  if (!data) throw std::runtime_error("mj_makeData failed");
  return data;
}

int WarningCount(const mjData& data) {
  int total = 0;
  for (int i = 0; i < mjNWARNING; ++i) total += data.warning[i].number;
  return total;
}

void ThrowOnWarnings(const mjData& data, const std::string& context) {
  if (WarningCount(data) == 0) return;
  std::string what = context + ": MuJoCo warnings:";
  for (int i = 0; i < mjNWARNING; ++i) {
    if (data.warning[i].number > 0) {
      what += std::string(" ") + WarningName(i) + " x" + std::to_string(data.warning[i].number) +
              " (last info " + std::to_string(data.warning[i].lastinfo) + ");";
    }
  }
  throw SimulationWarning(what);
}

}  // namespace sgad
