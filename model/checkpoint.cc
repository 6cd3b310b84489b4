#include "model/checkpoint.h"

#include <cstdio>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/hdf5/hdf5.h"
#include "common/isolate/isolate.h"
#include "model/denoiser.h"

namespace sgad {
namespace {

constexpr const char* kFormat = "sgad-policy-checkpoint";

/// The file `open()` makes (an hdf5::File factory); a CheckpointError `message` if it
/// fails with an hdf5::Error.
template <typename Open>
hdf5::File OpenOrFail(Open open, const std::string& message) {
  try {
    return open();
  } catch (const hdf5::Error&) {
    throw CheckpointError(message);
  }
}

/// Reads and writes one checkpoint file, turning every HDF5 failure into a
/// CheckpointError that names the file and the object.
class File {
 public:
  explicit File(hdf5::File file) : file_(std::move(file)), root_(file_.Root()) {}

  [[noreturn]] void Fail(const std::string& what) const {
    throw CheckpointError(fmt::format("checkpoint '{}': {}", file_.path(), what));
  }

  /// Runs `f`, turning an HDF5 error into a CheckpointError saying what was being done.
  template <typename F>
  auto Guard(const std::string& doing, F&& f) const -> decltype(f()) {
    try {
      return f();
    } catch (const hdf5::Error& e) {
      Fail(fmt::format("{}: {}", doing, e.what()));
    }
  }

  // ---- writing ----
  void WriteStringAttr(const char* name, const std::string& value) {
    Guard(fmt::format("cannot write attribute '{}'", name),
          [&] { root_.SetStringAttribute(name, value, hdf5::StringStorage::kFixedAscii); });
  }
  void WriteInt64Attr(const std::string& object, const char* name, int64_t value) {
    Guard(fmt::format("cannot write attribute '{}' of '{}'", name, object),
          [&] { root_.OpenGroup(object).SetIntAttribute(name, value); });
  }
  void WriteGroup(const std::string& path) {
    Guard(fmt::format("cannot create group '{}'", path), [&] { root_.CreateGroup(path); });
  }
  void WriteVector(const std::string& path, const Eigen::VectorXd& v) {
    Guard(fmt::format("cannot write dataset '{}'", path), [&] {
      root_.WriteDataset(path, {static_cast<hsize_t>(v.size())}, v.data());
    });
  }
  void WriteTensors(const std::string& group, const ParameterLayout& layout, const Vector& flat) {
    for (const TensorSpec& t : layout.tensors()) {
      // Row-major copy: numpy's weight[i, j] is Eigen's (i, j).
      const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm =
          TensorView(flat, t);
      std::vector<hsize_t> shape;
      for (int64_t d : t.shape()) shape.push_back(static_cast<hsize_t>(d));
      const std::string path = group + "/" + t.name;
      Guard(fmt::format("cannot write dataset '{}'", path),
            [&] { root_.WriteDataset(path, shape, rm.data()); });
    }
  }
  void Flush() {
    Guard("cannot flush", [&] { file_.Flush(); });
  }

  // ---- reading ----
  bool HasStringAttr(const char* name) const {
    return Guard(fmt::format("cannot look up attribute '{}'", name), [&] {
      return root_.HasAttribute(name) && root_.AttributeType(name) == hdf5::AttributeKind::kString;
    });
  }
  std::string ReadStringAttr(const char* name) const {
    if (!Guard("cannot read attributes", [&] { return root_.HasAttribute(name); })) {
      Fail(fmt::format("missing attribute '{}'", name));
    }
    if (!HasStringAttr(name)) Fail(fmt::format("attribute '{}' is not a string", name));
    return Guard(fmt::format("cannot read '{}'", name), [&] { return root_.ReadStringAttribute(name); });
  }
  int64_t ReadInt64Attr(const std::string& object, const char* name) const {
    const bool present = Guard("cannot read attributes", [&] {
      return root_.IsGroup(object) && root_.OpenGroup(object).HasAttribute(name);
    });
    if (!present) Fail(fmt::format("missing attribute '{}' of '{}'", name, object));
    return Guard(fmt::format("cannot read attribute '{}' of '{}' as an integer", name, object),
                 [&] { return root_.OpenGroup(object).ReadIntAttribute(name); });
  }
  bool Exists(const std::string& path) const {
    return Guard(fmt::format("cannot look up '{}'", path), [&] { return root_.Exists(path); });
  }
  /// Reads a dataset that must have exactly `shape`, into row-major `data`.
  template <typename T>
  void ReadDataset(const std::string& path, const std::vector<int64_t>& shape, T* data) const {
    if (!Exists(path)) Fail(fmt::format("missing tensor '{}'", path));
    if (!Guard("cannot look up", [&] { return root_.IsDataset(path); })) {
      Fail(fmt::format("'{}' is not a dataset", path));
    }
    const std::vector<hsize_t> dims =
        Guard(fmt::format("cannot read the shape of '{}'", path), [&] { return root_.DatasetShape(path); });
    bool match = dims.size() == shape.size();
    for (size_t i = 0; match && i < dims.size(); ++i) {
      match = dims[i] == static_cast<hsize_t>(shape[i]);
    }
    if (!match) {
      Fail(fmt::format("tensor '{}' has shape ({}), expected ({})", path, fmt::join(dims, ", "),
                       fmt::join(shape, ", ")));
    }
    Guard(fmt::format("cannot read tensor '{}' (truncated or corrupt file?)", path),
          [&] { root_.ReadDataset(path, data); });
  }
  Eigen::VectorXd ReadVector(const std::string& path, int n) const {
    Eigen::VectorXd v(n);
    ReadDataset(path, {n}, v.data());
    return v;
  }
  Vector ReadTensors(const std::string& group, const ParameterLayout& layout) const {
    Vector flat(layout.size());
    for (const TensorSpec& t : layout.tensors()) {
      Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm(t.rows, t.cols);
      ReadDataset(group + "/" + t.name, t.shape(), rm.data());
      if (!rm.allFinite()) Fail(fmt::format("tensor '{}/{}' holds NaN or Inf", group, t.name));
      TensorView(flat, t) = rm;
    }
    return flat;
  }

 private:
  hdf5::File file_;
  hdf5::Group root_;
};

void WriteNormalizer(File& f, const std::string& group, const Normalizer& n) {
  f.WriteVector(group + "/min", n.min());
  f.WriteVector(group + "/max", n.max());
  f.WriteVector(group + "/scale", n.scale());
  f.WriteVector(group + "/offset", n.offset());
}

Normalizer ReadNormalizer(const File& f, const std::string& group, int dim) {
  try {
    return Normalizer(f.ReadVector(group + "/min", dim), f.ReadVector(group + "/max", dim));
  } catch (const std::invalid_argument& e) {
    f.Fail(group + ": " + e.what());
  }
}

}  // namespace

void SaveCheckpoint(const std::string& path, const Checkpoint& ckpt) {
  const PolicyConfig& pc = ckpt.config.policy;
  std::unique_ptr<Denoiser> net;
  try {
    CheckPolicyConfig(pc);
    net = MakeDenoiser<float>(pc.network, ShapeOf(pc), 0);
  } catch (const std::exception& e) {
    throw CheckpointError(fmt::format("checkpoint '{}': bad config: {}", path, e.what()));
  }
  const ParameterLayout& layout = net->layout();
  const auto check_size = [&](const Vector& v, const char* what) {
    if (v.size() != layout.size()) {
      throw CheckpointError(fmt::format("checkpoint '{}': {} has {} values, the network {}", path,
                                        what, v.size(), layout.size()));
    }
  };
  check_size(ckpt.params, "params");
  check_size(ckpt.ema, "ema");
  if (ckpt.train_state) {
    check_size(ckpt.train_state->adam_m, "adam_m");
    check_size(ckpt.train_state->adam_v, "adam_v");
  }

  const std::string tmp = path + ".tmp";
  {
    hdf5::File created = OpenOrFail([&] { return hdf5::File::Create(tmp); },
                                    fmt::format("checkpoint '{}': cannot create file", tmp));
    File f(std::move(created));
    f.WriteStringAttr("format", kFormat);
    f.WriteStringAttr("config", ConfigToYaml(ckpt.config));
    f.WriteGroup("/normalizer");
    f.WriteInt64Attr("/", "schema_version", kCheckpointSchemaVersion);
    WriteNormalizer(f, "/normalizer/obs", ckpt.obs_normalizer);
    WriteNormalizer(f, "/normalizer/action", ckpt.action_normalizer);
    f.WriteTensors("/params", layout, ckpt.params);
    f.WriteTensors("/ema", layout, ckpt.ema);
    if (ckpt.train_state) {
      f.WriteGroup("/train_state");
      f.WriteInt64Attr("/train_state", "step", ckpt.train_state->step);
      f.WriteTensors("/train_state/adam_m", layout, ckpt.train_state->adam_m);
      f.WriteTensors("/train_state/adam_v", layout, ckpt.train_state->adam_v);
    }
    f.Flush();
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw CheckpointError(fmt::format("checkpoint '{}': cannot rename {} over it", path, tmp));
  }
}

namespace {

/// Reads checkpoint `path` in this process with libhdf5, which trusts the file's
/// structure; LoadCheckpoint runs it in an isolated child. `config_yaml` receives the
/// config attribute as stored.
Checkpoint ReadCheckpointFile(const std::string& path, std::string* config_yaml) {
  if (std::FILE* probe = std::fopen(path.c_str(), "rb")) {
    std::fclose(probe);
  } else {
    throw CheckpointError(fmt::format("checkpoint '{}': cannot open file", path));
  }
  if (!hdf5::File::IsHdf5(path)) {
    throw CheckpointError(fmt::format("checkpoint '{}': not an HDF5 file", path));
  }
  hdf5::File opened =
      OpenOrFail([&] { return hdf5::File::Open(path); },
                 fmt::format("checkpoint '{}': cannot open as HDF5 (truncated?)", path));
  File f(std::move(opened));
  if (!f.HasStringAttr("format") || f.ReadStringAttr("format") != kFormat) {
    f.Fail(fmt::format("not an sgad policy checkpoint (no format = \"{}\" attribute)", kFormat));
  }
  const int64_t version = f.ReadInt64Attr("/", "schema_version");
  if (version != kCheckpointSchemaVersion) {
    f.Fail(fmt::format("schema_version {} is not the supported {}", version,
                       kCheckpointSchemaVersion));
  }
  Checkpoint ckpt;
  std::unique_ptr<Denoiser> net;
  try {
    *config_yaml = f.ReadStringAttr("config");
    ckpt.config = ParseConfig<TrainingRunConfig>(*config_yaml, path + ":config");
    CheckPolicyConfig(ckpt.config.policy);
    net = MakeDenoiser<float>(ckpt.config.policy.network, ShapeOf(ckpt.config.policy), 0);
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    f.Fail(fmt::format("bad config: {}", e.what()));
  }
  const PolicyConfig& pc = ckpt.config.policy;
  ckpt.obs_normalizer = ReadNormalizer(f, "/normalizer/obs", pc.obs_dim);
  ckpt.action_normalizer = ReadNormalizer(f, "/normalizer/action", pc.action_dim);
  ckpt.params = f.ReadTensors("/params", net->layout());
  ckpt.ema = f.ReadTensors("/ema", net->layout());
  if (f.Exists("/train_state")) {
    TrainState ts;
    ts.step = f.ReadInt64Attr("/train_state", "step");
    ts.adam_m = f.ReadTensors("/train_state/adam_m", net->layout());
    ts.adam_v = f.ReadTensors("/train_state/adam_v", net->layout());
    ckpt.train_state = std::move(ts);
  }
  return ckpt;
}


/// The checkpoint as the bytes the isolated reader sends back.
std::string EncodeCheckpoint(const std::string& config_yaml, const Checkpoint& c) {
  ByteWriter w;
  w.Str(config_yaml);
  for (const Normalizer* n : {&c.obs_normalizer, &c.action_normalizer}) {
    w.U64(static_cast<uint64_t>(n->min().size()));
    w.F64s(n->min().data(), static_cast<size_t>(n->min().size()));
    w.F64s(n->max().data(), static_cast<size_t>(n->max().size()));
  }
  const auto vec = [&](const Vector& v) {
    w.U64(static_cast<uint64_t>(v.size()));
    w.F32s(v.data(), static_cast<size_t>(v.size()));
  };
  vec(c.params);
  vec(c.ema);
  w.U64(c.train_state ? 1 : 0);
  if (c.train_state) {
    w.I64(c.train_state->step);
    vec(c.train_state->adam_m);
    vec(c.train_state->adam_v);
  }
  return w.Take();
}

/// The checkpoint EncodeCheckpoint wrote, checked again here: the config parsed and
/// checked, every size equal to what the config's network needs, weights finite.
Checkpoint DecodeCheckpoint(const std::string& path, const std::string& bytes) {
  const auto fail = [&](const std::string& what) -> CheckpointError {
    return CheckpointError(fmt::format("checkpoint '{}': {}", path, what));
  };
  Checkpoint ckpt;
  try {
    ByteReader r(bytes, "the isolated reader's answer");
    ckpt.config = ParseConfig<TrainingRunConfig>(r.Str(64ull << 20), path + ":config");
    CheckPolicyConfig(ckpt.config.policy);
    const std::unique_ptr<Denoiser> net =
        MakeDenoiser<float>(ckpt.config.policy.network, ShapeOf(ckpt.config.policy), 0);
    const uint64_t size = static_cast<uint64_t>(net->layout().size());
    const auto normalizer = [&](int dim, const char* name) {
      if (r.U64() != static_cast<uint64_t>(dim)) throw fail(fmt::format("{} normalizer has the wrong size", name));
      r.Need(2 * static_cast<uint64_t>(dim) * sizeof(double));
      Eigen::VectorXd lo(dim), hi(dim);
      r.F64s(lo.data(), static_cast<size_t>(dim));
      r.F64s(hi.data(), static_cast<size_t>(dim));
      return Normalizer(lo, hi);
    };
    ckpt.obs_normalizer = normalizer(ckpt.config.policy.obs_dim, "obs");
    ckpt.action_normalizer = normalizer(ckpt.config.policy.action_dim, "action");
    const auto vec = [&](const char* name) {
      if (r.U64() != size) throw fail(fmt::format("{} has the wrong size", name));
      r.Need(size * sizeof(float));
      Vector v(static_cast<Eigen::Index>(size));
      r.F32s(v.data(), static_cast<size_t>(size));
      if (!v.allFinite()) throw fail(fmt::format("{} holds NaN or Inf", name));
      return v;
    };
    ckpt.params = vec("params");
    ckpt.ema = vec("ema");
    const uint64_t has_state = r.U64();
    if (has_state > 1) throw fail("malformed train_state flag");
    if (has_state == 1) {
      TrainState ts;
      ts.step = r.I64();
      ts.adam_m = vec("adam_m");
      ts.adam_v = vec("adam_v");
      ckpt.train_state = std::move(ts);
    }
    r.ExpectEnd();
  } catch (const CheckpointError&) {
    throw;
  } catch (const std::exception& e) {
    throw fail(e.what());
  }
  return ckpt;
}

}  // namespace

Checkpoint LoadCheckpoint(const std::string& path, const IsolationLimits& limits) {
  std::string bytes;
  try {
    bytes = RunIsolated([&] {
      std::string config_yaml;
      const Checkpoint c = ReadCheckpointFile(path, &config_yaml);
      return EncodeCheckpoint(config_yaml, c);
    }, limits);
  } catch (const IsolationError& e) {
    if (e.failure() == IsolationFailure::kThrew) throw CheckpointError(e.what());
    throw CheckpointError(fmt::format("checkpoint '{}': {}: the file is damaged or was not written by sgad",
                                      path, e.what()));
  }
  return DecodeCheckpoint(path, bytes);
}

}  // namespace sgad
