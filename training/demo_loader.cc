#include "training/demo_loader.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "common/robomimic/robomimic.h"

namespace sgad {

EpisodeDataset LoadRobomimicEpisodes(const std::string& path, const std::vector<std::string>& obs_keys) {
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

}  // namespace sgad
