#pragma once

// The soak of sgad-bench: many lockstep clients against one policy service for minutes,
// over udpm in a private network namespace (the service on its own thread and LCM
// instance, as in the lcm benchmark), with the process's resident memory sampled every
// second and chunks/s and latency quantiles reported per window, ending in a verdict on
// whether memory stays flat. Clients start a new episode every `episode_steps` steps, so
// per-episode state comes and goes as in a long sweep.

#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace sgad {

/// What to run.
struct SoakOptions {
  std::string url = "udpm://239.255.76.67:7667?ttl=0";  ///< LCM URL (udpm: in a private namespace)
  int clients = 64;           ///< lockstep clients
  double minutes = 10.0;      ///< run time, minutes
  double window_s = 60.0;     ///< reporting window, seconds (a "minute")
  int episode_steps = 300;    ///< control steps per client episode (8 per decision)
  bool authenticate = true;   ///< run with a fresh deployment key on both sides
  std::string checkpoint;     ///< policy checkpoint; empty: an untrained PushT-sized policy
  std::string scheduler = "ddim";  ///< sampling scheduler (empty: the policy's own)
  uint64_t seed = 1;          ///< seeds the untrained network
  /// Memory is flat if the last window's median RSS exceeds the second window's by at
  /// most this many MiB or `flat_fraction` of it, whichever is larger.
  double flat_mib = 2.0;
  double flat_fraction = 0.01;  ///< see flat_mib
};

/// One reporting window.
struct SoakWindow {
  int index = 0;             ///< 1-based window number
  double chunks_per_s = 0;   ///< chunks received per second, all clients
  double p50_us = 0;         ///< median observation -> chunk latency, microseconds
  double p99_us = 0;         ///< 99th percentile of the same, microseconds
  double rss_mib = 0;        ///< median RSS of the window's one-second samples, MiB
  double rss_max_mib = 0;    ///< largest RSS sample of the window, MiB
  int heartbeats = 0;        ///< policy status heartbeats received in the window
  int64_t resends = 0;       ///< observations re-sent after 2 s without an answer
  /// One JSON line: bench "soak", window, chunks_per_s, p50_us, p99_us, rss_mib,
  /// rss_max_mib, heartbeats, resends.
  std::string ToJson() const;
};

/// The whole run.
struct SoakResult {
  std::vector<SoakWindow> windows;     ///< one per window, in order
  std::vector<double> rss_samples_mib; ///< RSS every second, MiB
  int64_t chunks = 0;                  ///< chunks received in all
  int64_t episodes = 0;                ///< client episodes started
  int64_t auth_dropped = 0;            ///< messages authentication dropped (both sides)
  double growth_mib = 0;               ///< last window's median RSS - second window's, MiB
  bool flat = false;                   ///< growth within the bound of SoakOptions
  /// One JSON line: bench "soak_verdict", clients, minutes, chunks, episodes,
  /// rss_window2_mib, rss_last_mib, growth_mib, flat, auth, auth_dropped.
  std::string VerdictJson(const SoakOptions& options) const;
};

/// Runs the soak; prints each window's line to `progress` as it ends (JSON lines if
/// `json`). Needs at least two windows. Throws std::invalid_argument for bad options and
/// std::runtime_error if the service stops answering for 30 s. Not thread-safe.
SoakResult RunSoak(const SoakOptions& options, bool json, std::ostream& progress);

/// Prints the verdict line (JSON or text).
void PrintSoakVerdict(const SoakResult& result, const SoakOptions& options, bool json, std::ostream& out);

/// The resident set size of this process, MiB (from /proc/self/status; 0 if unknown).
/// Thread-safe.
double ResidentMib();

}  // namespace sgad
