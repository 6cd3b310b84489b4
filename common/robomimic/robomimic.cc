#include "common/robomimic/robomimic.h"

#include <sys/statvfs.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <cmath>
#include <numeric>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "common/check/check.h"
#include "common/hdf5/hdf5.h"

namespace sgad {
namespace {

const std::set<std::string>& ReservedNames() {
  static const std::set<std::string> names = {"obs",   "next_obs", "actions",
                                              "rewards", "dones",  "states"};
  return names;
}

/// Runs `f`, turning HDF5 errors into std::runtime_error with `context` in front.
template <typename F>
auto Guard(const std::string& context, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const hdf5::Error& e) {
    throw std::runtime_error(context + ": " + e.what());
  }
}

hsize_t Dim(Eigen::Index n) { return static_cast<hsize_t>(n); }

/// Bytes the datasets of `e` take, plus room for their metadata.
double EpisodeBytes(const RobomimicEpisode& e) {
  double bytes = 8.0 * (e.actions.size() + e.rewards.size() + e.states.size()) + 8.0 * e.dones.size();
  for (const auto& [key, m] : e.obs) bytes += 8.0 * m.size();
  for (const auto& [key, m] : e.next_obs) bytes += 8.0 * m.size();
  for (const auto& [group, datasets] : e.extras) {
    for (const auto& [key, m] : datasets) bytes += 8.0 * m.size();
  }
  const double objects = 8.0 + e.obs.size() + e.next_obs.size() + e.attributes.size() + 4.0 * e.extras.size();
  return bytes + 4096.0 * objects;
}

/// Free bytes for an unprivileged writer on the file system holding `path`; -1 if unknown.
double FreeBytes(const std::string& path) {
  std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  struct statvfs s {};
  if (statvfs(dir.c_str(), &s) != 0) return -1;
  return static_cast<double>(s.f_bavail) * static_cast<double>(s.f_frsize);
}

/// Refuses a write of about `bytes` (with a margin for the masks and the flush) before any
/// of it reaches the file when the device has less room, so a full disk never leaves half
/// a demo behind.
void RequireSpace(const std::string& context, const std::string& path, double bytes) {
  constexpr double kMargin = 256.0 * 1024;
  const double free = FreeBytes(path);
  if (free >= 0 && free < bytes + kMargin) {
    throw DiskFullError(fmt::format("{}: no space left on the device of {} ({}): about {:.0f} KiB needed, "
                                    "{:.0f} KiB free; nothing written",
                                    context, path, std::strerror(ENOSPC), (bytes + kMargin) / 1024,
                                    free / 1024));
  }
}

/// The name a demo is written under until it is complete.
constexpr const char* kIncomplete = "incomplete_demo";

void WriteMatrix(hdf5::Group& group, const std::string& name, const RowMatrix& m) {
  group.WriteDataset(name, {Dim(m.rows()), Dim(m.cols())}, m.data());
}

void SetAttribute(hdf5::Group& group, const std::string& name, const AttributeValue& value) {
  if (const auto* s = std::get_if<std::string>(&value)) {
    group.SetStringAttribute(name, *s);
  } else if (const auto* i = std::get_if<int64_t>(&value)) {
    group.SetIntAttribute(name, *i);
  } else if (const auto* u = std::get_if<uint64_t>(&value)) {
    group.SetUintAttribute(name, *u);
  } else if (const auto* d = std::get_if<double>(&value)) {
    group.SetFloatAttribute(name, *d);
  } else {
    group.SetBoolAttribute(name, std::get<bool>(value));
  }
}

/// Reads a typed attribute; false for a type outside AttributeValue.
bool ReadAttribute(const hdf5::Group& group, const std::string& name, AttributeValue* out) {
  switch (group.AttributeType(name)) {
    case hdf5::AttributeKind::kString: *out = group.ReadStringAttribute(name); return true;
    case hdf5::AttributeKind::kInteger: *out = group.ReadIntAttribute(name); return true;
    case hdf5::AttributeKind::kUnsigned: *out = group.ReadUintAttribute(name); return true;
    case hdf5::AttributeKind::kFloat: *out = group.ReadFloatAttribute(name); return true;
    case hdf5::AttributeKind::kBool: *out = group.ReadBoolAttribute(name); return true;
    default: return false;
  }
}

/// Reads a 1-D or 2-D numeric dataset as a matrix (1-D: one column).
RowMatrix ReadMatrix(const hdf5::Group& group, const std::string& name) {
  const std::vector<hsize_t> dims = group.DatasetShape(name);
  if (dims.empty() || dims.size() > 2) {
    throw std::runtime_error(group.path() + "/" + name + ": dataset has rank " +
                             std::to_string(dims.size()) + ", expected 1 or 2");
  }
  RowMatrix m(static_cast<Eigen::Index>(dims[0]),
              static_cast<Eigen::Index>(dims.size() == 2 ? dims[1] : 1));
  group.ReadDataset(name, m.data());
  return m;
}

std::vector<int64_t> ReadInt64Vector(const hdf5::Group& group, const std::string& name) {
  const std::vector<hsize_t> dims = group.DatasetShape(name);
  if (dims.size() != 1) {
    throw std::runtime_error(group.path() + "/" + name + ": dataset is not 1-D");
  }
  std::vector<int64_t> v(dims[0]);
  group.ReadDataset(name, v.data());
  return v;
}

std::map<std::string, RowMatrix> ReadGroupMatrices(const hdf5::Group& group) {
  std::map<std::string, RowMatrix> out;
  for (const std::string& name : group.DatasetNames()) out[name] = ReadMatrix(group, name);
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
  SGAD_THROW_UNLESS(rows == n, "RobomimicEpisode: " + what + " has " + std::to_string(rows) +
                                   " rows, expected num_samples " + std::to_string(n));
}

}  // namespace

void RobomimicEpisode::Validate() const {
  const int64_t n = NumSamples();
  SGAD_THROW_UNLESS(n > 0, "RobomimicEpisode: no samples (actions is empty)");
  SGAD_THROW_UNLESS(!obs.empty(), "RobomimicEpisode: no obs keys");
  CheckRows("rewards", rewards.size(), n);
  CheckRows("dones", static_cast<Eigen::Index>(dones.size()), n);
  if (states.rows() > 0) CheckRows("states", states.rows(), n);
  for (const auto& [key, m] : obs) {
    CheckRows("obs/" + key, m.rows(), n);
    auto it = next_obs.find(key);
    SGAD_THROW_UNLESS(it != next_obs.end(), "RobomimicEpisode: next_obs lacks key '" + key + "'");
    CheckRows("next_obs/" + key, it->second.rows(), n);
    SGAD_THROW_UNLESS(it->second.cols() == m.cols(),
                      "RobomimicEpisode: next_obs/" + key + " width differs from obs");
  }
  SGAD_THROW_UNLESS(next_obs.size() == obs.size(), "RobomimicEpisode: next_obs has keys obs lacks");
  for (const auto& entry : extras) {
    const std::string& group = entry.first;
    SGAD_THROW_UNLESS(!ReservedNames().count(group) && !group.empty() &&
                          group.find('/') == std::string::npos,
                      "RobomimicEpisode: extra group name '" + group + "' is reserved or invalid");
  }
  SGAD_THROW_UNLESS(!attributes.count("num_samples"),
                    "RobomimicEpisode: attribute 'num_samples' is reserved");
}

RobomimicWriter::RobomimicWriter(const std::string& path, const std::string& env_args_json)
    : path_(path) {
  Guard("RobomimicWriter(" + path + ")", [&] {
    file_ = std::make_unique<hdf5::File>(hdf5::File::Create(path));
    hdf5::Group data = file_->Root().CreateGroup("data");
    data.SetIntAttribute("total", 0);
    data.SetStringAttribute("env_args", env_args_json);
    file_->Flush();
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
  const std::string context = "RobomimicWriter(" + path_ + ") " + name;
  if (check_space_) RequireSpace(context, path_, EpisodeBytes(episode));
  // Written under a temporary name and renamed when complete: a failure part way (the
  // disk filling up despite the check above) removes the temporary group, and no reader
  // ever sees a demo_<i> that is not whole.
  Guard(context, [&] {
    hdf5::Group data = file_->Root().OpenGroup("data");
    if (data.Exists(kIncomplete)) data.Unlink(kIncomplete);
  });
  try {
    Guard(context, [&] { WriteDemo(episode); });
  } catch (...) {
    try {
      hdf5::Group data = file_->Root().OpenGroup("data");
      if (data.Exists(kIncomplete)) data.Unlink(kIncomplete);
    } catch (const std::exception&) {
      // Reported by the rethrow below; the temporary name is never read as a demo.
    }
    throw;
  }
  Guard(context, [&] {
    hdf5::Group data = file_->Root().OpenGroup("data");
    if (H5Lmove(data.id(), kIncomplete, data.id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0) {
      H5Eclear2(H5E_DEFAULT);
      throw hdf5::Error("cannot rename the complete demo");
    }
    total_ += episode.NumSamples();
    data.SetIntAttribute("total", total_);
    file_->Flush();
  });
  demos_.push_back(name);
  return name;
}

void RobomimicWriter::WriteDemo(const RobomimicEpisode& episode) {
  {
    hdf5::Group data = file_->Root().OpenGroup("data");
    hdf5::Group demo = data.CreateGroup(kIncomplete);
    demo.SetIntAttribute("num_samples", episode.NumSamples());
    for (const auto& [key, value] : episode.attributes) SetAttribute(demo, key, value);
    WriteMatrix(demo, "actions", episode.actions);
    demo.WriteDataset("rewards", {Dim(episode.rewards.size())}, episode.rewards.data());
    demo.WriteDataset("dones", {episode.dones.size()}, episode.dones.data());
    if (episode.states.rows() > 0) WriteMatrix(demo, "states", episode.states);
    hdf5::Group obs = demo.CreateGroup("obs");
    for (const auto& [key, m] : episode.obs) WriteMatrix(obs, key, m);
    hdf5::Group next_obs = demo.CreateGroup("next_obs");
    for (const auto& [key, m] : episode.next_obs) WriteMatrix(next_obs, key, m);
    for (const auto& [group_name, datasets] : episode.extras) {
      hdf5::Group g = demo.CreateGroup(group_name);
      for (const auto& [key, m] : datasets) WriteMatrix(g, key, m);
    }
  }
  file_->Flush();
}

void RobomimicWriter::WriteMask(const std::string& name, const std::vector<std::string>& demos) {
  if (!file_) throw std::logic_error("RobomimicWriter(" + path_ + "): WriteMask after Close");
  for (const std::string& d : demos) {
    SGAD_THROW_UNLESS(std::find(demos_.begin(), demos_.end(), d) != demos_.end(),
                      "RobomimicWriter: mask '" + name + "' names unknown demo '" + d + "'");
  }
  if (check_space_) RequireSpace("RobomimicWriter(" + path_ + ") mask/" + name, path_, 64.0 * demos.size() + 4096);
  Guard("RobomimicWriter(" + path_ + ") mask/" + name, [&] {
    hdf5::Group mask = file_->Root().OpenOrCreateGroup("mask");
    if (mask.Exists(name)) mask.Unlink(name);
    // numpy's dtype 'S<width>': fixed-length, null-padded byte strings.
    mask.WriteStrings(name, demos);
    file_->Flush();
  });
}

void RobomimicWriter::SetDataAttribute(const std::string& name, const AttributeValue& value) {
  if (!file_) throw std::logic_error("RobomimicWriter(" + path_ + "): write after Close");
  SGAD_THROW_UNLESS(name != "total" && name != "env_args",
                    "RobomimicWriter: data attribute '" + name + "' is managed by the writer");
  Guard("RobomimicWriter(" + path_ + ") data attr " + name, [&] {
    hdf5::Group data = file_->Root().OpenGroup("data");
    SetAttribute(data, name, value);
    file_->Flush();
  });
}

void RobomimicWriter::SetEnvArgs(const std::string& env_args_json) {
  if (!file_) throw std::logic_error("RobomimicWriter(" + path_ + "): write after Close");
  Guard("RobomimicWriter(" + path_ + ") env_args", [&] {
    hdf5::Group data = file_->Root().OpenGroup("data");
    data.SetStringAttribute("env_args", env_args_json);
    file_->Flush();
  });
}

void RobomimicWriter::WriteTable(const std::string& group, const std::string& name,
                                 const RowMatrix& rows) {
  if (!file_) throw std::logic_error("RobomimicWriter(" + path_ + "): write after Close");
  SGAD_THROW_UNLESS(!group.empty() && group != "data" && group != "mask" && !name.empty() &&
                        group.find('/') == std::string::npos && name.find('/') == std::string::npos,
                    "RobomimicWriter: invalid table '" + group + "/" + name + "'");
  if (check_space_) RequireSpace("RobomimicWriter(" + path_ + ") " + group + "/" + name, path_, 8.0 * rows.size() + 4096);
  Guard("RobomimicWriter(" + path_ + ") " + group + "/" + name, [&] {
    hdf5::Group g = file_->Root().OpenOrCreateGroup(group);
    if (g.Exists(name)) g.Unlink(name);
    WriteMatrix(g, name, rows);
    file_->Flush();
  });
}

void RobomimicWriter::Close() {
  if (!file_) return;
  Guard("RobomimicWriter(" + path_ + ") close", [&] { file_->Close(); });
  file_.reset();
}

RobomimicReader::RobomimicReader(const std::string& path) : path_(path) {
  Guard("RobomimicReader(" + path + ")", [&] {
    file_ = std::make_unique<hdf5::File>(hdf5::File::Open(path));
  });
  if (!Guard(path, [&] { return file_->Root().IsGroup("data"); })) {
    throw std::runtime_error("RobomimicReader(" + path + "): no 'data' group");
  }
}

RobomimicReader::~RobomimicReader() = default;

std::string RobomimicReader::DataAttribute(const std::string& name) const {
  return Guard("RobomimicReader(" + path_ + ") data attr " + name, [&] {
    return file_->Root().OpenGroup("data").ReadStringAttribute(name);
  });
}

AttributeValue RobomimicReader::TypedDataAttribute(const std::string& name) const {
  return Guard("RobomimicReader(" + path_ + ") data attr " + name, [&] {
    AttributeValue value;
    if (!ReadAttribute(file_->Root().OpenGroup("data"), name, &value)) {
      throw std::runtime_error("attribute '" + name + "' has a type other than string, integer, "
                               "float or boolean");
    }
    return value;
  });
}

std::vector<std::string> RobomimicReader::DataAttributeNames() const {
  return Guard("RobomimicReader(" + path_ + ") data attrs",
               [&] { return file_->Root().OpenGroup("data").AttributeNames(); });
}

RowMatrix RobomimicReader::ReadTable(const std::string& group, const std::string& name) const {
  return Guard("RobomimicReader(" + path_ + ") " + group + "/" + name,
               [&] { return ReadMatrix(file_->Root().OpenGroup(group), name); });
}

std::string RobomimicReader::EnvArgs() const {
  return Guard(path_ + " env_args", [&] {
    const hdf5::Group data = file_->Root().OpenGroup("data");
    return data.HasAttribute("env_args") ? data.ReadStringAttribute("env_args") : std::string();
  });
}

int64_t RobomimicReader::Total() const {
  return Guard(path_ + " total", [&] { return file_->Root().OpenGroup("data").ReadIntAttribute("total"); });
}

std::vector<std::string> RobomimicReader::DemoNames() const {
  std::vector<std::string> names =
      Guard(path_, [&] { return file_->Root().OpenGroup("data").GroupNames(); });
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
    return file_->Root().OpenGroup("data/" + demo).ReadIntAttribute("num_samples");
  });
}

RobomimicEpisode RobomimicReader::ReadEpisode(const std::string& demo) const {
  return Guard(path_ + " " + demo, [&] {
    const hdf5::Group root = file_->Root();
    if (!root.IsGroup("data/" + demo)) throw std::runtime_error(path_ + ": no demo '" + demo + "'");
    const hdf5::Group g = root.OpenGroup("data/" + demo);
    RobomimicEpisode e;
    e.actions = ReadMatrix(g, "actions");
    const RowMatrix rewards = ReadMatrix(g, "rewards");
    e.rewards = Eigen::Map<const Eigen::VectorXd>(rewards.data(), rewards.size());
    e.dones = ReadInt64Vector(g, "dones");
    if (g.IsDataset("states")) e.states = ReadMatrix(g, "states");
    for (const std::string& group : g.GroupNames()) {
      const hdf5::Group child = g.OpenGroup(group);
      if (group == "obs") {
        e.obs = ReadGroupMatrices(child);
      } else if (group == "next_obs") {
        e.next_obs = ReadGroupMatrices(child);
      } else {
        e.extras[group] = ReadGroupMatrices(child);
      }
    }
    for (const std::string& name : g.AttributeNames()) {
      AttributeValue value;
      if (name != "num_samples" && ReadAttribute(g, name, &value)) e.attributes[name] = value;
    }
    const int64_t num_samples = g.ReadIntAttribute("num_samples");
    if (num_samples != e.NumSamples()) {
      throw std::runtime_error(path_ + ": " + demo + " num_samples " + std::to_string(num_samples) +
                               " disagrees with actions rows " + std::to_string(e.NumSamples()));
    }
    return e;
  });
}

std::vector<std::string> RobomimicReader::MaskNames() const {
  return Guard(path_ + " mask", [&] {
    const hdf5::Group root = file_->Root();
    if (!root.IsGroup("mask")) return std::vector<std::string>();
    return root.OpenGroup("mask").DatasetNames();
  });
}

std::vector<std::string> RobomimicReader::Mask(const std::string& name) const {
  return Guard(path_ + " mask/" + name, [&] {
    const hdf5::Group root = file_->Root();
    if (!root.IsDataset("mask/" + name)) throw std::runtime_error(path_ + ": no mask '" + name + "'");
    return root.ReadStrings("mask/" + name);
  });
}

std::string AttributeText(const AttributeValue& value) {
  if (const auto* s = std::get_if<std::string>(&value)) return *s;
  if (const auto* i = std::get_if<int64_t>(&value)) return std::to_string(*i);
  if (const auto* u = std::get_if<uint64_t>(&value)) return std::to_string(*u);
  if (const auto* d = std::get_if<double>(&value)) return fmt::format("{}", *d);
  return std::get<bool>(value) ? "true" : "false";
}

std::map<std::string, std::vector<std::string>> TrainValidSplit(
    const std::vector<std::string>& demos, double valid_fraction, std::mt19937_64& rng) {
  SGAD_THROW_UNLESS(valid_fraction >= 0.0 && valid_fraction < 1.0,
                    "TrainValidSplit: valid_fraction must be in [0, 1), got " +
                        std::to_string(valid_fraction));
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
