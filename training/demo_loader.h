#pragma once

// Reads robomimic-format HDF5 demonstrations (DESIGN section 4) into an EpisodeDataset.

#include <string>
#include <vector>

#include "common/isolate/isolate.h"
#include "training/dataset.h"

namespace sgad {

/// Loads every data/demo_<i> of `path`: observations are obs/<key> for `obs_keys`
/// concatenated in that order, actions are `actions`. Fails with DatasetError naming the
/// file, demo and key on a missing or unreadable file, a missing key (listing the keys
/// present), no keys requested, no demos, or data the dataset's Validate() rejects. The
/// file is parsed in an isolated child process (common/isolate), so a damaged or crafted
/// file that crashes or hangs libhdf5 becomes a DatasetError here.
/// `limits` bound the child (time, memory, size of what it sends back).
/// Not thread-safe (HDF5).
EpisodeDataset LoadRobomimicEpisodes(const std::string& path, const std::vector<std::string>& obs_keys,
                                     const IsolationLimits& limits = {});

}  // namespace sgad
