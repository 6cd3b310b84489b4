#include "training/demo_loader.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/isolate/isolate.h"
#include "common/robomimic/robomimic.h"

namespace sgad {
namespace {

/// Reads the demos in this process with libhdf5, which trusts the file's structure;
/// LoadRobomimicEpisodes runs it in an isolated child.
EpisodeDataset ReadEpisodesFile(const std::string& path, const std::vector<std::string>& obs_keys) {
  EpisodeDataset data;
  try {
    const RobomimicReader reader(path);
    const std::vector<std::string> demos = reader.DemoNames();
    if (demos.empty()) throw DatasetError(fmt::format("dataset '{}': no demos under data/", path));
    for (const std::string& demo : demos) {
      const RobomimicEpisode ep = reader.ReadEpisode(demo);
      std::vector<std::string> present;
      for (const auto& kv : ep.obs) present.push_back(kv.first);
      if (obs_keys.empty()) {
        throw DatasetError(fmt::format("dataset '{}': policy.obs_keys is empty; the demos have obs "
                                       "keys: {}", path, fmt::join(present, ", ")));
      }
      Episode e;
      e.name = demo;
      const Eigen::Index n = ep.NumSamples();
      Eigen::Index dim = 0;
      for (const std::string& key : obs_keys) {
        const auto it = ep.obs.find(key);
        if (it == ep.obs.end()) {
          throw DatasetError(fmt::format("dataset '{}': {} has no obs/{} (it has: {})", path, demo,
                                         key, fmt::join(present, ", ")));
        }
        dim += it->second.cols();
      }
      std::vector<int> widths;
      for (const std::string& key : obs_keys) widths.push_back(static_cast<int>(ep.obs.at(key).cols()));
      if (data.episodes.empty()) {
        data.obs_key_dims = widths;
      } else if (widths != data.obs_key_dims) {
        throw DatasetError(fmt::format("dataset '{}': {} has obs key widths [{}], {} has [{}]", path,
                                       demo, fmt::join(widths, ", "), data.episodes[0].name,
                                       fmt::join(data.obs_key_dims, ", ")));
      }
      e.obs.resize(dim, n);
      Eigen::Index row = 0;
      for (const std::string& key : obs_keys) {
        const RowMatrix& m = ep.obs.at(key);
        if (m.rows() != n) {
          throw DatasetError(fmt::format("dataset '{}': {}/obs/{} has {} rows, actions have {}", path,
                                         demo, key, m.rows(), n));
        }
        e.obs.middleRows(row, m.cols()) = m.transpose();
        row += m.cols();
      }
      e.actions = ep.actions.transpose();
      data.episodes.push_back(std::move(e));
    }
  } catch (const DatasetError&) {
    throw;
  } catch (const std::exception& e) {
    throw DatasetError(fmt::format("dataset '{}': {}", path, e.what()));
  }
  try {
    data.Validate();
  } catch (const DatasetError& e) {
    throw DatasetError(fmt::format("dataset '{}': {}", path, e.what()));
  }
  return data;
}


/// The episodes as the bytes the isolated reader sends back.
std::string EncodeEpisodes(const EpisodeDataset& data) {
  ByteWriter w;
  w.U64(data.obs_key_dims.size());
  for (int d : data.obs_key_dims) w.U64(static_cast<uint64_t>(d));
  w.U64(data.episodes.size());
  for (const Episode& e : data.episodes) {
    w.Str(e.name);
    for (const Eigen::MatrixXd* m : {&e.obs, &e.actions}) {
      w.U64(static_cast<uint64_t>(m->rows()));
      w.U64(static_cast<uint64_t>(m->cols()));
      w.F64s(m->data(), static_cast<size_t>(m->size()));
    }
  }
  return w.Take();
}

/// The episodes EncodeEpisodes wrote; every size is checked against the bytes left
/// before anything is allocated for it.
EpisodeDataset DecodeEpisodes(const std::string& bytes) {
  ByteReader r(bytes, "the isolated reader's answer");
  EpisodeDataset data;
  const uint64_t keys = r.Count(bytes.size() / 8, "obs key count");
  for (uint64_t i = 0; i < keys; ++i) {
    data.obs_key_dims.push_back(static_cast<int>(r.Count(1u << 20, "obs key width")));
  }
  const uint64_t n = r.Count(bytes.size() / 40, "episode count");
  data.episodes.reserve(static_cast<size_t>(n));
  for (uint64_t i = 0; i < n; ++i) {
    Episode e;
    e.name = r.Str(4096);
    for (Eigen::MatrixXd* m : {&e.obs, &e.actions}) {
      const uint64_t rows = r.Count(1u << 20, "rows");
      const uint64_t cols = r.Count(1u << 30, "columns");
      r.Need(rows * cols * sizeof(double));
      m->resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
      r.F64s(m->data(), static_cast<size_t>(rows * cols));
    }
    data.episodes.push_back(std::move(e));
  }
  r.ExpectEnd();
  return data;
}

}  // namespace

EpisodeDataset LoadRobomimicEpisodes(const std::string& path, const std::vector<std::string>& obs_keys,
                                     const IsolationLimits& limits) {
  std::string bytes;
  try {
    bytes = RunIsolated([&] { return EncodeEpisodes(ReadEpisodesFile(path, obs_keys)); }, limits);
  } catch (const IsolationError& e) {
    if (e.failure() == IsolationFailure::kThrew) throw DatasetError(e.what());
    throw DatasetError(fmt::format("dataset '{}': {}: the file is damaged or not a robomimic dataset", path,
                                   e.what()));
  }
  EpisodeDataset data;
  try {
    data = DecodeEpisodes(bytes);
    data.Validate();
  } catch (const std::exception& e) {
    throw DatasetError(fmt::format("dataset '{}': {}", path, e.what()));
  }
  return data;
}

}  // namespace sgad
