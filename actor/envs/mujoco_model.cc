#include "actor/envs/mujoco_model.h"

#include <cstring>
#include <mutex>
#include <vector>

namespace dfc::actor {
namespace {

// Each env counts the warnings of its own mjData (BadStateWarnings); the text is dropped.
void DropWarning(const char* /*message*/) {}

// mjVFS holds 2000 file names of 1000 bytes: ~2 MB, so it lives on the heap.
struct Vfs {
  Vfs() { mj_defaultVFS(&vfs); }
  ~Vfs() { mj_deleteVFS(&vfs); }
  mjVFS vfs;
};

}  // namespace

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] { mju_user_warning = DropWarning; });
}

StatusOr<SharedModel> CompileMjcf(const std::string& xml, const std::string& name) {
  InstallMujocoHandlers();
  // mj_loadXML keeps global compiler state: one compilation at a time.
  static std::mutex compile_mutex;
  std::lock_guard<std::mutex> lock(compile_mutex);
  auto vfs = std::make_unique<Vfs>();
  const std::string file = name + ".xml";
  if (mj_makeEmptyFileVFS(&vfs->vfs, file.c_str(), static_cast<int>(xml.size())) != 0) {
    return Status::Error("model " + name + ": MuJoCo's virtual file system refused the MJCF");
  }
  const int index = mj_findFileVFS(&vfs->vfs, file.c_str());
  std::memcpy(vfs->vfs.filedata[index], xml.data(), xml.size());
  std::vector<char> error(1000, '\0');
  mjModel* model =
      mj_loadXML(file.c_str(), &vfs->vfs, error.data(), static_cast<int>(error.size()));
  if (model == nullptr) {
    return Status::Error("model " + name + ": MuJoCo could not compile the generated MJCF: " +
                         std::string(error.data()));
  }
  return SharedModel(model, [](const mjModel* m) { mj_deleteModel(const_cast<mjModel*>(m)); });
}

DataPtr MakeData(const mjModel* model) {
  return DataPtr(mj_makeData(model), [](mjData* d) { mj_deleteData(d); });
}

}  // namespace dfc::actor
