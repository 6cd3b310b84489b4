#include "model/checkpoint.h"

#include <cstdio>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <hdf5.h>

#include "model/denoiser.h"

namespace sgad {
namespace {

constexpr const char* kFormat = "sgad-policy-checkpoint";

/// Silences HDF5's automatic error printing for its lifetime, restoring it afterwards.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// Owns an HDF5 identifier and closes it with `close`.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// Reads and writes one checkpoint file, turning every HDF5 failure into a
/// CheckpointError that names the file and the object.
class File {
 public:
  File(std::string path, hid_t id) : path_(std::move(path)), file_(id, H5Fclose) {}

  [[noreturn]] void Fail(const std::string& what) const {
    throw CheckpointError(fmt::format("checkpoint '{}': {}", path_, what));
  }

  // ---- writing ----
  void WriteStringAttr(const char* name, const std::string& value) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), value.size() + 1);
    H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attr(H5Acreate2(file_.get(), name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
    if (!attr.ok() || H5Awrite(attr.get(), type.get(), value.c_str()) < 0) {
      Fail(fmt::format("cannot write attribute '{}'", name));
    }
  }
  void WriteInt64Attr(const std::string& object, const char* name, int64_t value) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attr(H5Acreate_by_name(file_.get(), object.c_str(), name, H5T_STD_I64LE, space.get(),
                                  H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
    if (!attr.ok() || H5Awrite(attr.get(), H5T_NATIVE_INT64, &value) < 0) {
      Fail(fmt::format("cannot write attribute '{}' of '{}'", name, object));
    }
  }
  void WriteGroup(const std::string& path) {
    Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
    H5Pset_create_intermediate_group(lcpl.get(), 1);
    Handle g(H5Gcreate2(file_.get(), path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g.ok()) Fail(fmt::format("cannot create group '{}'", path));
  }
  /// Writes row-major data of `shape` as a dataset of `file_type`.
  void WriteDataset(const std::string& path, const std::vector<hsize_t>& shape, hid_t file_type,
                    hid_t mem_type, const void* data) {
    Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
    H5Pset_create_intermediate_group(lcpl.get(), 1);
    Handle space(H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr), H5Sclose);
    Handle ds(H5Dcreate2(file_.get(), path.c_str(), file_type, space.get(), lcpl.get(), H5P_DEFAULT,
                         H5P_DEFAULT),
              H5Dclose);
    if (!ds.ok() || H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
      Fail(fmt::format("cannot write dataset '{}'", path));
    }
  }
  void WriteVector(const std::string& path, const Eigen::VectorXd& v) {
    WriteDataset(path, {static_cast<hsize_t>(v.size())}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data());
  }
  void WriteTensors(const std::string& group, const ParameterLayout& layout, const Vector& flat) {
    for (const TensorSpec& t : layout.tensors()) {
      // Row-major copy: numpy's weight[i, j] is Eigen's (i, j).
      const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm =
          TensorView(flat, t);
      std::vector<hsize_t> shape;
      for (int64_t d : t.shape()) shape.push_back(static_cast<hsize_t>(d));
      WriteDataset(group + "/" + t.name, shape, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, rm.data());
    }
  }

  // ---- reading ----
  std::string ReadStringAttr(const char* name) const {
    if (H5Aexists(file_.get(), name) <= 0) Fail(fmt::format("missing attribute '{}'", name));
    Handle attr(H5Aopen(file_.get(), name, H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(attr.get()), H5Tclose);
    if (!attr.ok() || H5Tget_class(type.get()) != H5T_STRING) {
      Fail(fmt::format("attribute '{}' is not a string", name));
    }
    std::string out;
    if (H5Tis_variable_str(type.get()) > 0) {
      char* s = nullptr;
      Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), H5T_VARIABLE);
      if (H5Aread(attr.get(), mem.get(), &s) < 0 || !s) Fail(fmt::format("cannot read '{}'", name));
      out = s;
      H5free_memory(s);
    } else {
      const size_t size = H5Tget_size(type.get());
      std::vector<char> buf(size + 1, '\0');
      if (H5Aread(attr.get(), type.get(), buf.data()) < 0) Fail(fmt::format("cannot read '{}'", name));
      out = buf.data();
    }
    return out;
  }
  int64_t ReadInt64Attr(const std::string& object, const char* name) const {
    if (H5Aexists_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT) <= 0) {
      Fail(fmt::format("missing attribute '{}' of '{}'", name, object));
    }
    Handle attr(H5Aopen_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
    int64_t v = 0;
    if (!attr.ok() || H5Aread(attr.get(), H5T_NATIVE_INT64, &v) < 0) {
      Fail(fmt::format("cannot read attribute '{}' of '{}' as an integer", name, object));
    }
    return v;
  }
  bool Exists(const std::string& path) const {
    // Check each prefix: H5Lexists fails on a missing intermediate group.
    for (size_t pos = path.find('/', 1);; pos = path.find('/', pos + 1)) {
      const std::string prefix = path.substr(0, pos);
      if (H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
      if (pos == std::string::npos) return true;
    }
  }
  /// Reads a dataset that must have exactly `shape`, into row-major `data`.
  void ReadDataset(const std::string& path, const std::vector<int64_t>& shape, hid_t mem_type,
                   void* data) const {
    if (!Exists(path)) Fail(fmt::format("missing tensor '{}'", path));
    Handle ds(H5Dopen2(file_.get(), path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!ds.ok()) Fail(fmt::format("'{}' is not a dataset", path));
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
    if (rank >= 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    bool match = rank == static_cast<int>(shape.size());
    for (size_t i = 0; match && i < dims.size(); ++i) {
      match = dims[i] == static_cast<hsize_t>(shape[i]);
    }
    if (!match) {
      std::vector<std::string> got;
      for (hsize_t d : dims) got.push_back(std::to_string(d));
      Fail(fmt::format("tensor '{}' has shape ({}), expected ({})", path, fmt::join(got, ", "),
                       fmt::join(shape, ", ")));
    }
    if (H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
      Fail(fmt::format("cannot read tensor '{}' (truncated or corrupt file?)", path));
    }
  }
  Eigen::VectorXd ReadVector(const std::string& path, int n) const {
    Eigen::VectorXd v(n);
    ReadDataset(path, {n}, H5T_NATIVE_DOUBLE, v.data());
    return v;
  }
  Vector ReadTensors(const std::string& group, const ParameterLayout& layout) const {
    Vector flat(layout.size());
    for (const TensorSpec& t : layout.tensors()) {
      Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm(t.rows, t.cols);
      ReadDataset(group + "/" + t.name, t.shape(), H5T_NATIVE_FLOAT, rm.data());
      if (!rm.allFinite()) Fail(fmt::format("tensor '{}/{}' holds NaN or Inf", group, t.name));
      TensorView(flat, t) = rm;
    }
    return flat;
  }

  hid_t id() const { return file_.get(); }

 private:
  std::string path_;
  Handle file_;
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
  QuietHdf5 quiet;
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
    const hid_t id = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (id < 0) throw CheckpointError(fmt::format("checkpoint '{}': cannot create file", tmp));
    File f(tmp, id);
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
    if (H5Fflush(f.id(), H5F_SCOPE_GLOBAL) < 0) f.Fail("cannot flush");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw CheckpointError(fmt::format("checkpoint '{}': cannot rename {} over it", path, tmp));
  }
}

Checkpoint LoadCheckpoint(const std::string& path) {
  QuietHdf5 quiet;
  if (std::FILE* probe = std::fopen(path.c_str(), "rb")) {
    std::fclose(probe);
  } else {
    throw CheckpointError(fmt::format("checkpoint '{}': cannot open file", path));
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    throw CheckpointError(fmt::format("checkpoint '{}': not an HDF5 file", path));
  }
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) {
    throw CheckpointError(fmt::format("checkpoint '{}': cannot open as HDF5 (truncated?)", path));
  }
  File f(path, id);
  if (H5Aexists(f.id(), "format") <= 0 || f.ReadStringAttr("format") != kFormat) {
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
    ckpt.config = ParseConfig<TrainingRunConfig>(f.ReadStringAttr("config"), path + ":config");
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

}  // namespace sgad
