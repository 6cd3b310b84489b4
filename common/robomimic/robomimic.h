#pragma once

// robomimic-format HDF5 datasets, shared by the demo generator, the logger and the
// trainer:
//
//   data                      attrs: total (int64, sum of num_samples), env_args (JSON)
//   data/demo_<i>             attrs: num_samples (int64), plus optional typed attrs
//                             (string, int64, float64 or bool, as h5py reads them)
//     actions   (N, A) f64    rewards (N) f64    dones (N) int64    states (N, S) f64
//     obs/<key> (N, d) f64    next_obs/<key> (N, d) f64
//     <extra group>/<name> (rows, cols) f64       (ours: chunks, latencies, drift, ...)
//   mask/<name>               fixed-length byte strings naming demos (e.g. train, valid)
//
// The writer flushes the file after every episode, so a crash loses at most the episode
// in progress.

#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace sgad {

namespace hdf5 {
class File;
}  // namespace hdf5

/// A row-major double matrix: one row per sample.
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A typed attribute value: stored as an HDF5 string, int64, uint64 (e.g. a full 64-bit
/// seed), float64 or boolean, so h5py reads a str, numpy.int64, numpy.uint64,
/// numpy.float64 or numpy.bool_.
using AttributeValue = std::variant<std::string, int64_t, uint64_t, double, bool>;

/// One robomimic episode (demo) in memory. N = actions.rows() samples. Plain data.
struct RobomimicEpisode {
  std::map<std::string, RowMatrix> obs;       ///< obs/<key>, (N, dim) each
  std::map<std::string, RowMatrix> next_obs;  ///< next_obs/<key>, same keys and shapes as obs
  RowMatrix actions;                          ///< (N, action dim)
  Eigen::VectorXd rewards;                    ///< (N)
  std::vector<int64_t> dones;                 ///< (N), 1 on the terminal step
  RowMatrix states;                           ///< (N, state dim); 0 rows: not written
  /// Extra groups of ours beside the standard ones: group -> dataset -> matrix (any
  /// row count). Names must not clash with obs, next_obs or the standard datasets.
  std::map<std::string, std::map<std::string, RowMatrix>> extras;
  /// Typed attributes of the demo group (e.g. the expert's behaviour mode, the seed).
  std::map<std::string, AttributeValue> attributes;

  /// Number of samples N.
  int64_t NumSamples() const { return actions.rows(); }
  /// Throws std::invalid_argument naming the first inconsistency (row counts, keys,
  /// reserved names).
  void Validate() const;
};

/// Writes a robomimic HDF5 file, one episode at a time. Not thread-safe; one writer per
/// file (HDF5 itself is not thread-safe in Debian's serial build).
class RobomimicWriter {
 public:
  /// Creates (truncates) `path` with data/env_args = `env_args_json`. Throws
  /// std::runtime_error naming the path on failure.
  RobomimicWriter(const std::string& path, const std::string& env_args_json);
  /// Closes the file.
  ~RobomimicWriter();
  RobomimicWriter(const RobomimicWriter&) = delete;
  RobomimicWriter& operator=(const RobomimicWriter&) = delete;

  /// Validates and writes `episode` as the next data/demo_<i>, updates data/total and
  /// flushes to disk. Returns the demo's name. Throws on invalid input or I/O failure;
  /// throws DiskFullError, before writing anything, when the device lacks room for it.
  /// The demo is written under a temporary name and renamed when complete, so a failed
  /// Append never leaves a partial demo_<i>, and a later Append reuses the index.
  std::string Append(const RobomimicEpisode& episode);
  /// Writes mask/<name> listing `demos` (each must have been appended). Replaces an
  /// existing mask of that name. Flushes.
  void WriteMask(const std::string& name, const std::vector<std::string>& demos);
  /// Sets a typed attribute on the `data` group (besides total and env_args). Flushes.
  void SetDataAttribute(const std::string& name, const AttributeValue& value);
  /// Replaces data/env_args (JSON text), e.g. once the run's settings are known. Flushes.
  void SetEnvArgs(const std::string& env_args_json);
  /// Writes (or replaces) the top-level dataset `<group>/<name>` beside `data`, e.g. a
  /// log's service status over time. `group` must not be "data" or "mask". Flushes.
  void WriteTable(const std::string& group, const std::string& name, const RowMatrix& rows);
  /// Whether writes check the device's free space first (DiskFullError); on by default.
  /// Off only to test what a write that fails part way leaves behind.
  void set_check_space(bool on) { check_space_ = on; }
  /// Names of the demos appended so far, in order.
  const std::vector<std::string>& DemoNames() const { return demos_; }
  /// Sum of num_samples over the demos appended so far.
  int64_t TotalSamples() const { return total_; }
  /// Flushes and closes the file; later calls do nothing. Throws on I/O failure.
  void Close();

 private:
  /// Writes every group and dataset of `episode` under the temporary name. Throws.
  void WriteDemo(const RobomimicEpisode& episode);

  std::string path_;
  std::unique_ptr<hdf5::File> file_;
  std::vector<std::string> demos_;
  int64_t total_ = 0;
  bool check_space_ = true;
};

/// A write refused because the device holding the file has no room for it (ENOSPC),
/// checked before anything is written.
class DiskFullError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads a robomimic HDF5 file (ours, or robomimic's) in this process. Every dataset is
/// checked before libhdf5 reads it, but libhdf5 decodes object headers unchecked: a
/// crafted file can crash it. Files from elsewhere go through LoadRobomimicEpisodes
/// (training/demo_loader.h), which runs this reader in an isolated child process.
/// Not thread-safe.
class RobomimicReader {
 public:
  /// Opens `path` read-only. Throws std::runtime_error naming the path on failure or when
  /// it has no `data` group.
  explicit RobomimicReader(const std::string& path);
  ~RobomimicReader();
  RobomimicReader(const RobomimicReader&) = delete;
  RobomimicReader& operator=(const RobomimicReader&) = delete;

  /// data/env_args (JSON text); empty if absent.
  std::string EnvArgs() const;
  /// data/total.
  int64_t Total() const;
  /// Demo names under data, ordered by their numeric suffix (demo_2 before demo_10).
  std::vector<std::string> DemoNames() const;
  /// Reads one demo fully (1-D datasets of extra groups come back as one column).
  /// Throws std::runtime_error naming the demo if it is missing or malformed.
  RobomimicEpisode ReadEpisode(const std::string& demo) const;
  /// num_samples attribute of a demo.
  int64_t NumSamples(const std::string& demo) const;
  /// A string attribute of the `data` group; throws std::runtime_error if it is absent
  /// or not a string.
  std::string DataAttribute(const std::string& name) const;
  /// A typed attribute of the `data` group; throws std::runtime_error if it is absent.
  AttributeValue TypedDataAttribute(const std::string& name) const;
  /// Names of the attributes of the `data` group (every type, total and env_args too).
  std::vector<std::string> DataAttributeNames() const;
  /// The top-level dataset `<group>/<name>` written by RobomimicWriter::WriteTable.
  /// Throws std::runtime_error if it does not exist.
  RowMatrix ReadTable(const std::string& group, const std::string& name) const;
  /// Names of the masks under mask/ (empty if there is none).
  std::vector<std::string> MaskNames() const;
  /// The demo names of mask/<name>. Throws std::runtime_error if it does not exist.
  std::vector<std::string> Mask(const std::string& name) const;

 private:
  std::string path_;
  std::unique_ptr<hdf5::File> file_;
};

/// The attribute's value as text: strings as they are, numbers in their shortest exact
/// form, booleans "true"/"false". Thread-safe.
std::string AttributeText(const AttributeValue& value);

/// Splits demo names into {"train", "valid"} masks: a seeded shuffle, then the first
/// round(valid_fraction * n) names (at least 1 when n >= 2 and the fraction is > 0) are
/// the validation set. Each output list keeps the input order. Throws
/// std::invalid_argument for a fraction outside [0, 1). Thread-safe.
std::map<std::string, std::vector<std::string>> TrainValidSplit(
    const std::vector<std::string>& demos, double valid_fraction, std::mt19937_64& rng);

}  // namespace sgad
