#include "common/robomimic/robomimic.h"

#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <set>
#include <stdexcept>

namespace sgad {
namespace {

const std::set<std::string>& ReservedNames() {
  static const std::set<std::string> names = {"obs",   "next_obs", "actions",
                                              "rewards", "dones",  "states"};
  return names;
}

/// Runs `f`, turning HDF5 exceptions into std::runtime_error with `context`.
template <typename F>
auto Guard(const std::string& context, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const H5::Exception& e) {
    throw std::runtime_error(context + ": HDF5 error in " + e.getFuncName() + ": " +
                             e.getDetailMsg());
  }
}

/// HDF5's C++ API prints every exception's stack by default; we report them ourselves.
/// This switches the printing off process-wide, once.
void SilenceHdf5() {
  static const bool once = [] {
    H5::Exception::dontPrint();
    return true;
  }();
  (void)once;
}

void WriteMatrix(H5::Group& group, const std::string& name, const RowMatrix& m) {
  const hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
  H5::DataSpace space(2, dims);
  H5::DataSet ds = group.createDataSet(name, H5::PredType::NATIVE_DOUBLE, space);
  if (m.size() > 0) ds.write(m.data(), H5::PredType::NATIVE_DOUBLE);
}

void WriteVector(H5::Group& group, const std::string& name, const double* data, hsize_t n) {
  H5::DataSpace space(1, &n);
  H5::DataSet ds = group.createDataSet(name, H5::PredType::NATIVE_DOUBLE, space);
  if (n > 0) ds.write(data, H5::PredType::NATIVE_DOUBLE);
}

void WriteInt64Vector(H5::Group& group, const std::string& name, const std::vector<int64_t>& v) {
  const hsize_t n = v.size();
  H5::DataSpace space(1, &n);
  H5::DataSet ds = group.createDataSet(name, H5::PredType::NATIVE_INT64, space);
  if (n > 0) ds.write(v.data(), H5::PredType::NATIVE_INT64);
}

void SetInt64Attribute(H5::H5Object& obj, const std::string& name, int64_t value) {
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::Attribute a = obj.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT64, &value);
}

void SetStringAttribute(H5::H5Object& obj, const std::string& name, const std::string& value) {
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value);
}

int64_t ReadInt64Attribute(const H5::H5Object& obj, const std::string& name) {
  int64_t value = 0;
  obj.openAttribute(name).read(H5::PredType::NATIVE_INT64, &value);
  return value;
}

std::string ReadStringAttribute(const H5::H5Object& obj, const std::string& name) {
  H5::Attribute a = obj.openAttribute(name);
  H5::StrType type = a.getStrType();
  std::string value;
  if (type.isVariableStr()) {
    a.read(type, value);
  } else {
    std::vector<char> buf(type.getSize() + 1, '\0');
    a.read(type, buf.data());
    value.assign(buf.data());
  }
  return value;
}

/// Reads a 1-D or 2-D numeric dataset as a matrix (1-D: one column).
RowMatrix ReadMatrix(const H5::Group& group, const std::string& name) {
  H5::DataSet ds = group.openDataSet(name);
  H5::DataSpace space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  if (rank < 1 || rank > 2) {
    throw std::runtime_error("dataset '" + name + "' has rank " + std::to_string(rank));
  }
  hsize_t dims[2] = {0, 1};
  space.getSimpleExtentDims(dims);
  RowMatrix m(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(rank == 2 ? dims[1] : 1));
  if (m.size() > 0) ds.read(m.data(), H5::PredType::NATIVE_DOUBLE);
  return m;
}

std::vector<int64_t> ReadInt64Vector(const H5::Group& group, const std::string& name) {
  H5::DataSet ds = group.openDataSet(name);
  hsize_t n = 0;
  ds.getSpace().getSimpleExtentDims(&n);
  std::vector<int64_t> v(n);
  if (n > 0) ds.read(v.data(), H5::PredType::NATIVE_INT64);
  return v;
}

std::vector<std::string> ChildNames(const H5::Group& group, H5O_type_t type) {
  std::vector<std::string> names;
  for (hsize_t i = 0; i < group.getNumObjs(); ++i) {
    const std::string name = group.getObjnameByIdx(i);
    if (group.childObjType(name) == type) names.push_back(name);
  }
  return names;
}

std::map<std::string, RowMatrix> ReadGroupMatrices(const H5::Group& group) {
  std::map<std::string, RowMatrix> out;
  for (const std::string& name : ChildNames(group, H5O_TYPE_DATASET)) {
    out[name] = ReadMatrix(group, name);
  }
  return out;
}

/// The numeric suffix of "demo_<i>", or -1 for other names.
long DemoIndex(const std::string& name) {
  if (name.rfind("demo_", 0) != 0 || name.size() == 5) return -1;
  for (size_t i = 5; i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return -1;
  }
  return std::stol(name.substr(5));
}

void CheckRows(const std::string& what, Eigen::Index rows, int64_t n) {
  if (rows != n) {
    throw std::invalid_argument("RobomimicEpisode: " + what + " has " + std::to_string(rows) +
                                " rows, expected num_samples " + std::to_string(n));
  }
}

}  // namespace

void RobomimicEpisode::Validate() const {
  const int64_t n = NumSamples();
  if (n <= 0) throw std::invalid_argument("RobomimicEpisode: no samples (actions is empty)");
  if (obs.empty()) throw std::invalid_argument("RobomimicEpisode: no obs keys");
  CheckRows("rewards", rewards.size(), n);
  CheckRows("dones", static_cast<Eigen::Index>(dones.size()), n);
  if (states.rows() > 0) CheckRows("states", states.rows(), n);
  for (const auto& [key, m] : obs) {
    CheckRows("obs/" + key, m.rows(), n);
    auto it = next_obs.find(key);
    if (it == next_obs.end()) {
      throw std::invalid_argument("RobomimicEpisode: next_obs lacks key '" + key + "'");
    }
    CheckRows("next_obs/" + key, it->second.rows(), n);
    if (it->second.cols() != m.cols()) {
      throw std::invalid_argument("RobomimicEpisode: next_obs/" + key + " width differs from obs");
    }
  }
  if (next_obs.size() != obs.size()) {
    throw std::invalid_argument("RobomimicEpisode: next_obs has keys obs lacks");
  }
  for (const auto& [group, datasets] : extras) {
    if (ReservedNames().count(group) || group.empty() || group.find('/') != std::string::npos) {
      throw std::invalid_argument("RobomimicEpisode: extra group name '" + group +
                                  "' is reserved or invalid");
    }
    (void)datasets;
  }
  for (const auto& [name, value] : attributes) {
    if (name == "num_samples") {
      throw std::invalid_argument("RobomimicEpisode: attribute 'num_samples' is reserved");
    }
    (void)value;
  }
}

RobomimicWriter::RobomimicWriter(const std::string& path, const std::string& env_args_json)
    : path_(path) {
  SilenceHdf5();
  Guard("RobomimicWriter(" + path + ")", [&] {
    file_ = std::make_unique<H5::H5File>(path, H5F_ACC_TRUNC);
    H5::Group data = file_->createGroup("data");
    SetInt64Attribute(data, "total", 0);
    SetStringAttribute(data, "env_args", env_args_json);
    file_->flush(H5F_SCOPE_GLOBAL);
  });
}

RobomimicWriter::~RobomimicWriter() {
  try {
    Close();
  } catch (const std::exception&) {
    // Destructors must not throw; Close() reports errors to callers that call it.
  }
}

std::string RobomimicWriter::Append(const RobomimicEpisode& episode) {
  if (!file_) throw std::logic_error("RobomimicWriter(" + path_ + "): Append after Close");
  episode.Validate();
  const std::string name = "demo_" + std::to_string(demos_.size());
  Guard("RobomimicWriter(" + path_ + ") " + name, [&] {
    H5::Group data = file_->openGroup("data");
    H5::Group demo = data.createGroup(name);
    SetInt64Attribute(demo, "num_samples", episode.NumSamples());
    for (const auto& [key, value] : episode.attributes) SetStringAttribute(demo, key, value);
    WriteMatrix(demo, "actions", episode.actions);
    WriteVector(demo, "rewards", episode.rewards.data(), episode.rewards.size());
    WriteInt64Vector(demo, "dones", episode.dones);
    if (episode.states.rows() > 0) WriteMatrix(demo, "states", episode.states);
    H5::Group obs = demo.createGroup("obs");
    for (const auto& [key, m] : episode.obs) WriteMatrix(obs, key, m);
    H5::Group next_obs = demo.createGroup("next_obs");
    for (const auto& [key, m] : episode.next_obs) WriteMatrix(next_obs, key, m);
    for (const auto& [group_name, datasets] : episode.extras) {
      H5::Group g = demo.createGroup(group_name);
      for (const auto& [key, m] : datasets) WriteMatrix(g, key, m);
    }
    total_ += episode.NumSamples();
    SetInt64Attribute(data, "total", total_);
    file_->flush(H5F_SCOPE_GLOBAL);
  });
  demos_.push_back(name);
  return name;
}

void RobomimicWriter::WriteMask(const std::string& name, const std::vector<std::string>& demos) {
  if (!file_) throw std::logic_error("RobomimicWriter(" + path_ + "): WriteMask after Close");
  for (const std::string& d : demos) {
    if (std::find(demos_.begin(), demos_.end(), d) == demos_.end()) {
      throw std::invalid_argument("RobomimicWriter: mask '" + name + "' names unknown demo '" + d +
                                  "'");
    }
  }
  Guard("RobomimicWriter(" + path_ + ") mask/" + name, [&] {
    H5::Group mask = file_->nameExists("mask") ? file_->openGroup("mask") : file_->createGroup("mask");
    if (mask.nameExists(name)) mask.unlink(name);
    size_t width = 1;
    for (const std::string& d : demos) width = std::max(width, d.size());
    // numpy's dtype 'S<width>': fixed-length, null-padded byte strings.
    H5::StrType type(H5::PredType::C_S1, width);
    type.setStrpad(H5T_STR_NULLPAD);
    std::vector<char> buf(width * demos.size(), '\0');
    for (size_t i = 0; i < demos.size(); ++i) {
      std::copy(demos[i].begin(), demos[i].end(), buf.begin() + i * width);
    }
    const hsize_t n = demos.size();
    H5::DataSet ds = mask.createDataSet(name, type, H5::DataSpace(1, &n));
    if (n > 0) ds.write(buf.data(), type);
    file_->flush(H5F_SCOPE_GLOBAL);
  });
}

void RobomimicWriter::SetDataAttribute(const std::string& name, const std::string& value) {
  if (!file_) throw std::logic_error("RobomimicWriter(" + path_ + "): write after Close");
  if (name == "total" || name == "env_args") {
    throw std::invalid_argument("RobomimicWriter: data attribute '" + name + "' is managed");
  }
  Guard("RobomimicWriter(" + path_ + ") data attr " + name, [&] {
    H5::Group data = file_->openGroup("data");
    SetStringAttribute(data, name, value);
    file_->flush(H5F_SCOPE_GLOBAL);
  });
}

void RobomimicWriter::WriteTable(const std::string& group, const std::string& name,
                                 const RowMatrix& rows) {
  if (!file_) throw std::logic_error("RobomimicWriter(" + path_ + "): write after Close");
  if (group.empty() || group == "data" || group == "mask" || name.empty() ||
      group.find('/') != std::string::npos || name.find('/') != std::string::npos) {
    throw std::invalid_argument("RobomimicWriter: invalid table '" + group + "/" + name + "'");
  }
  Guard("RobomimicWriter(" + path_ + ") " + group + "/" + name, [&] {
    H5::Group g = file_->nameExists(group) ? file_->openGroup(group) : file_->createGroup(group);
    if (g.nameExists(name)) g.unlink(name);
    WriteMatrix(g, name, rows);
    file_->flush(H5F_SCOPE_GLOBAL);
  });
}

void RobomimicWriter::Close() {
  if (!file_) return;
  Guard("RobomimicWriter(" + path_ + ") close", [&] {
    file_->flush(H5F_SCOPE_GLOBAL);
    file_->close();
  });
  file_.reset();
}

RobomimicReader::RobomimicReader(const std::string& path) : path_(path) {
  SilenceHdf5();
  Guard("RobomimicReader(" + path + ")", [&] {
    file_ = std::make_unique<H5::H5File>(path, H5F_ACC_RDONLY);
  });
  if (!Guard(path, [&] { return file_->nameExists("data"); })) {
    throw std::runtime_error("RobomimicReader(" + path + "): no 'data' group");
  }
}

RobomimicReader::~RobomimicReader() = default;

std::string RobomimicReader::DataAttribute(const std::string& name) const {
  return Guard("RobomimicReader(" + path_ + ") data attr " + name, [&] {
    return ReadStringAttribute(file_->openGroup("data"), name);
  });
}

std::vector<std::string> RobomimicReader::DataAttributeNames() const {
  return Guard("RobomimicReader(" + path_ + ") data attrs", [&] {
    const H5::Group data = file_->openGroup("data");
    std::vector<std::string> names;
    for (int i = 0; i < data.getNumAttrs(); ++i) {
      const H5::Attribute a = data.openAttribute(static_cast<unsigned int>(i));
      if (a.getTypeClass() == H5T_STRING) names.push_back(a.getName());
    }
    return names;
  });
}

RowMatrix RobomimicReader::ReadTable(const std::string& group, const std::string& name) const {
  return Guard("RobomimicReader(" + path_ + ") " + group + "/" + name, [&] {
    return ReadMatrix(file_->openGroup(group), name);
  });
}

std::string RobomimicReader::EnvArgs() const {
  return Guard(path_ + " env_args", [&] {
    H5::Group data = file_->openGroup("data");
    return data.attrExists("env_args") ? ReadStringAttribute(data, "env_args") : std::string();
  });
}

int64_t RobomimicReader::Total() const {
  return Guard(path_ + " total", [&] { return ReadInt64Attribute(file_->openGroup("data"), "total"); });
}

std::vector<std::string> RobomimicReader::DemoNames() const {
  std::vector<std::string> names =
      Guard(path_, [&] { return ChildNames(file_->openGroup("data"), H5O_TYPE_GROUP); });
  std::stable_sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    const long ia = DemoIndex(a), ib = DemoIndex(b);
    if (ia >= 0 && ib >= 0) return ia < ib;
    if ((ia >= 0) != (ib >= 0)) return ia >= 0;
    return a < b;
  });
  return names;
}

int64_t RobomimicReader::NumSamples(const std::string& demo) const {
  return Guard(path_ + " " + demo, [&] {
    return ReadInt64Attribute(file_->openGroup("data/" + demo), "num_samples");
  });
}

RobomimicEpisode RobomimicReader::ReadEpisode(const std::string& demo) const {
  return Guard(path_ + " " + demo, [&] {
    if (!file_->nameExists("data/" + demo)) {
      throw std::runtime_error(path_ + ": no demo '" + demo + "'");
    }
    H5::Group g = file_->openGroup("data/" + demo);
    RobomimicEpisode e;
    e.actions = ReadMatrix(g, "actions");
    const RowMatrix rewards = ReadMatrix(g, "rewards");
    e.rewards = Eigen::Map<const Eigen::VectorXd>(rewards.data(), rewards.size());
    e.dones = ReadInt64Vector(g, "dones");
    if (g.nameExists("states")) e.states = ReadMatrix(g, "states");
    for (const std::string& group : ChildNames(g, H5O_TYPE_GROUP)) {
      H5::Group child = g.openGroup(group);
      if (group == "obs") {
        e.obs = ReadGroupMatrices(child);
      } else if (group == "next_obs") {
        e.next_obs = ReadGroupMatrices(child);
      } else {
        e.extras[group] = ReadGroupMatrices(child);
      }
    }
    for (int i = 0, n = g.getNumAttrs(); i < n; ++i) {
      H5::Attribute a = g.openAttribute(static_cast<unsigned>(i));
      if (a.getTypeClass() == H5T_STRING) e.attributes[a.getName()] = ReadStringAttribute(g, a.getName());
    }
    const int64_t num_samples = ReadInt64Attribute(g, "num_samples");
    if (num_samples != e.NumSamples()) {
      throw std::runtime_error(path_ + ": " + demo + " num_samples " + std::to_string(num_samples) +
                               " disagrees with actions rows " + std::to_string(e.NumSamples()));
    }
    return e;
  });
}

std::vector<std::string> RobomimicReader::MaskNames() const {
  return Guard(path_ + " mask", [&] {
    if (!file_->nameExists("mask")) return std::vector<std::string>();
    return ChildNames(file_->openGroup("mask"), H5O_TYPE_DATASET);
  });
}

std::vector<std::string> RobomimicReader::Mask(const std::string& name) const {
  return Guard(path_ + " mask/" + name, [&] {
    if (!file_->nameExists("mask") || !file_->openGroup("mask").nameExists(name)) {
      throw std::runtime_error(path_ + ": no mask '" + name + "'");
    }
    H5::DataSet ds = file_->openDataSet("mask/" + name);
    hsize_t n = 0;
    ds.getSpace().getSimpleExtentDims(&n);
    H5::StrType type = ds.getStrType();
    std::vector<std::string> out;
    if (type.isVariableStr()) {
      std::vector<char*> ptrs(n, nullptr);
      if (n > 0) ds.read(ptrs.data(), type);
      for (char* p : ptrs) out.emplace_back(p ? p : "");
      H5::DataSet::vlenReclaim(ptrs.data(), type, ds.getSpace());
    } else {
      const size_t width = type.getSize();
      std::vector<char> buf(width * n + 1, '\0');
      if (n > 0) ds.read(buf.data(), type);
      for (hsize_t i = 0; i < n; ++i) {
        const char* s = buf.data() + i * width;
        out.emplace_back(s, strnlen(s, width));
      }
    }
    return out;
  });
}

std::map<std::string, std::vector<std::string>> TrainValidSplit(
    const std::vector<std::string>& demos, double valid_fraction, std::mt19937_64& rng) {
  if (!(valid_fraction >= 0.0 && valid_fraction < 1.0)) {
    throw std::invalid_argument("TrainValidSplit: valid_fraction must be in [0, 1), got " +
                                std::to_string(valid_fraction));
  }
  const size_t n = demos.size();
  size_t n_valid = static_cast<size_t>(std::lround(valid_fraction * static_cast<double>(n)));
  if (valid_fraction > 0.0 && n >= 2) n_valid = std::max<size_t>(n_valid, 1);
  n_valid = std::min(n_valid, n == 0 ? 0 : n - 1);
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  // Fisher-Yates with our own index draws, so the split is the same on every platform.
  for (size_t i = n; i > 1; --i) {
    const size_t j = static_cast<size_t>(rng() % i);
    std::swap(order[i - 1], order[j]);
  }
  std::vector<bool> valid(n, false);
  for (size_t k = 0; k < n_valid; ++k) valid[order[k]] = true;
  std::map<std::string, std::vector<std::string>> out{{"train", {}}, {"valid", {}}};
  for (size_t i = 0; i < n; ++i) out[valid[i] ? "valid" : "train"].push_back(demos[i]);
  return out;
}

}  // namespace sgad
