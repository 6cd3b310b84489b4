#pragma once

// RAII ownership of MuJoCo models and data, and MJCF loading from strings or files.

#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>

namespace sgad {

namespace internal {
/// Deleter calling mj_deleteModel. Stateless; thread-safe.
struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
/// Deleter calling mj_deleteData. Stateless; thread-safe.
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
}  // namespace internal

/// Owning handle of a compiled MuJoCo model.
using MjModelPtr = std::unique_ptr<mjModel, internal::MjModelDeleter>;
/// Owning handle of MuJoCo simulation data (belongs to one model; not thread-safe to share).
using MjDataPtr = std::unique_ptr<mjData, internal::MjDataDeleter>;

/// Compiles MJCF text held in memory (through a MuJoCo virtual file system, so nothing
/// touches the disk). `name` names the model in error messages and must end in ".xml".
/// Throws std::runtime_error with MuJoCo's compiler message on failure. Thread-safe.
MjModelPtr LoadModelFromString(const std::string& xml, const std::string& name = "model.xml");

/// Compiles the MJCF file `main` out of an in-memory file set (name -> contents), so the
/// model may <include> the others by name. Throws std::runtime_error naming `main` and
/// MuJoCo's message on failure, or if `main` is not in `files`. Thread-safe.
MjModelPtr LoadModelFromStrings(const std::string& main,
                                const std::map<std::string, std::string>& files);

/// Routes MuJoCo's warning messages (an unstable simulation, a full contact buffer) to
/// this process's log (spdlog, level warn, prefixed "MuJoCo: ") instead of MuJoCo's
/// default, which prints to stdout and appends to MUJOCO_LOG.TXT in the working directory.
/// Does nothing when a warning hook is already installed (a test fixture's, say). The model
/// loaders below call it once per process. Not thread-safe with other writers of MuJoCo's
/// process-wide hooks.
void RouteMujocoWarningsToLog();

/// Compiles an MJCF file from disk. Throws std::runtime_error naming the file and
/// MuJoCo's message on failure. Thread-safe.
MjModelPtr LoadModelFromFile(const std::string& path);

/// Id of the object `name` of `type` in `model`. Throws std::logic_error
/// "<what>: missing <name>" when the model has none (a broken embedded model). Thread-safe.
int ModelObjectId(const mjModel& model, mjtObj type, const std::string& name,
                  const std::string& what);

/// Allocates simulation data for `model` (which must outlive it). Throws on failure.
MjDataPtr MakeData(const mjModel& model);

/// Total number of warnings MuJoCo has recorded in `data` since its last reset
/// (sum of mjData::warning[i].number). Thread-safe for concurrent readers.
int WarningCount(const mjData& data);

/// MuJoCo recorded a warning (an unstable simulation, bad positions or velocities, a
/// full contact buffer) while it ran: what() names each warning type.
class SimulationWarning : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws SimulationWarning naming each MuJoCo warning type recorded in `data`,
/// prefixed by `context`; does nothing when there is none.
void ThrowOnWarnings(const mjData& data, const std::string& context);

}  // namespace sgad
