#pragma once

// The transport benchmark of sgad-bench: observation published -> action chunk received,
// over LCM, for several numbers of lockstep clients served by one policy service, with
// the in-process cost of the same decisions alongside so the transport overhead shows.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace sgad {

/// What to measure.
struct LcmBenchOptions {
  /// LCM URL. udpm runs inside a private network namespace this process creates.
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  /// Create the private network namespace (needs root); off: run where we are (inside
  /// a namespace made by the caller).
  bool isolate = true;
  std::vector<int> clients = {1, 8, 64};  ///< client counts measured
  int decisions = 40;   ///< timed decisions per client and count
  int warmup = 3;       ///< untimed decisions per client first
  std::string checkpoint;  ///< policy checkpoint; empty: an untrained PushT-sized policy
  std::string scheduler = "ddim";  ///< sample with this scheduler (empty: the policy's own)
  uint64_t seed = 1;    ///< seeds the untrained network
};

/// One measured client count.
struct LcmBenchRow {
  int clients = 0;
  double median_us = 0;     ///< observation published -> its chunk received, microseconds
  double p99_us = 0;        ///< 99th percentile of the same, microseconds
  double chunks_per_s = 0;  ///< chunks received per second, all clients together
  double sampler_us = 0;    ///< in-process median of one decision batch of `clients` requests
  double batch_mean = 0;    ///< mean number of decisions the service batched together
  /// One JSON line: bench "lcm", clients, median_us, p99_us, chunks_per_s, sampler_us,
  /// transport_us (median_us - sampler_us), batch_mean, url.
  std::string ToJson(const std::string& url) const;
};

/// Enters a private network namespace with `lo` up and a multicast route on it, so udpm
/// traffic stays on this machine. Call before any thread or LCM instance exists. Throws
/// std::runtime_error saying why (not root, no iproute2).
void EnterPrivateNetwork();

/// Runs the benchmark: a PolicyNode on its own thread and LCM instance, and the clients
/// on another, in lockstep. Throws std::runtime_error on failure. Not thread-safe.
std::vector<LcmBenchRow> RunLcmBench(const LcmBenchOptions& options);

/// Prints rows as JSON lines or as a table.
void PrintLcmBench(const std::vector<LcmBenchRow>& rows, const std::string& url, bool json,
                   std::ostream& out);

}  // namespace sgad
