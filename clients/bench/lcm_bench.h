#pragma once

// The transport benchmark of sgad-bench: observation published -> action chunk received,
// over LCM, for several numbers of lockstep clients served by one policy service. Each
// chunk carries the service's compute time of its batch, so the overhead of a request
// (end-to-end minus compute: transport, queueing, decoding, publishing) is measured per
// request.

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
  /// Timed decisions per client and count (rounds of all clients). One slow round holds
  /// every client's sample, so a p99 that is not one round's needs well over 100 rounds.
  int decisions = 200;
  int warmup = 3;       ///< untimed rounds first
  std::string checkpoint;  ///< policy checkpoint; empty: an untrained PushT-sized policy
  std::string scheduler = "ddim";  ///< sample with this scheduler (empty: the policy's own)
  uint64_t seed = 1;    ///< seeds the untrained network
  int max_batch = 64;   ///< the service's server.max_batch
  /// The service's lcm.publish_lanes, each measured in turn (every client count).
  std::vector<int> publish_lanes = {1};
  /// The lcm.receive of the service and the clients ("lcm", "direct"), each measured in
  /// turn (every lane setting and client count).
  std::vector<std::string> receive = {"lcm", "direct"};
  /// The lcm.send of the service and the clients ("lcm", "direct"), each measured in turn
  /// with every receive mode; "direct" with one publish lane only (other lane settings
  /// are measured with "lcm").
  std::vector<std::string> send = {"lcm", "direct"};
  /// Where the service sends and the clients listen, when not `url` (udpm://, another
  /// group or port): the service's lcm.publish_url. Empty: one URL for both directions.
  std::string chunk_url;
  /// A chunk not received this long after its observation was published counts as lost,
  /// and the benchmark fails, milliseconds.
  int chunk_timeout_ms = 2000;
  /// Test hook: the clients ignore every k-th chunk they receive, as if it were lost
  /// (0: none), so the failure path can be tested without a lossy network.
  int drop_every = 0;
  /// If set, this file is emptied when the command starts and every timed request is
  /// written to it as a JSON line (client count,
  /// receive and send modes, lanes, chunk URL, round, client, end_to_end_us, compute_us, queue_us,
  /// to_service_send_wait_us, to_client_us, batch), to look at the tail.
  std::string samples_path;
};

/// One measured client count. Times in microseconds, over the timed requests.
struct LcmBenchRow {
  int clients = 0;
  int chunks = 0;            ///< timed chunks received (clients x decisions)
  double median_us = 0;      ///< observation published -> its chunk received
  double p99_us = 0;         ///< 99th percentile of the same
  double compute_median_us = 0;   ///< the service's compute time of the answering batch
  double overhead_median_us = 0;  ///< per request: end-to-end minus its batch's compute
  double overhead_p99_us = 0;     ///< 99th percentile of the same
  double queue_median_us = 0;     ///< receipt at the service -> its batch's start
  /// The rest of the overhead, per request (medians): a chunk published -> received
  /// (one host, one clock; the chunk's utime is its publish time); and what is left,
  /// observation published -> received by the service plus the wait from its batch's
  /// compute end to its chunk's publish (the chunks built and sent before it): the chunk
  /// reports neither moment, so the two are not told apart.
  double to_service_send_wait_median_us = 0;
  double to_client_median_us = 0;
  double chunks_per_s = 0;   ///< chunks received per second, all clients together
  double batch_mean = 0;     ///< mean decisions per batch, as the chunks report them
  int batch_min = 0;         ///< smallest batch a timed chunk came from
  int batch_max = 0;         ///< largest batch a timed chunk came from
  double whole_rounds = 0;   ///< share of timed chunks whose batch held every client
  double load1 = 0;          ///< the 1-minute load average when the count finished
  int publish_lanes = 1;     ///< the service's LCM send lanes (lcm.publish_lanes)
  std::string receive = "lcm";  ///< lcm.receive of both sides
  std::string send = "lcm";     ///< lcm.send of both sides
  std::string chunk_url;     ///< the service's lcm.publish_url (empty: the url)
  /// One JSON line: bench "lcm", every field above and the url.
  std::string ToJson(const std::string& url) const;
};

/// The machine's own cost of the system calls every LCM message takes (a send; on the
/// receiving side a select, a recvmsg, and a pipe write and read to the handling thread),
/// measured in the same run as the transport: on a virtual machine that traps system
/// calls they, not the service, set the floor of the per-request overhead.
struct SyscallCost {
  double null_syscall_us = 0;   ///< one getppid system call, median of rounds, us
  double udp_send_recv_us = 0;  ///< one 400-byte loopback UDP datagram sent and received, us
  /// One JSON line: bench "syscall" and the fields above.
  std::string ToJson() const;
};

/// Measures SyscallCost (about a second). Needs a loopback interface that is up (the
/// private namespace has one). Throws std::runtime_error if a socket call fails.
SyscallCost MeasureSyscallCost();

/// Enters a private network namespace with `lo` up and a multicast route on it, so udpm
/// traffic stays on this machine. Call before any thread or LCM instance exists. Throws
/// std::runtime_error saying why (not root, no iproute2).
void EnterPrivateNetwork();

/// Runs the benchmark: a PolicyNode on its own thread and LCM instance, and the clients
/// on another, in rounds (every client publishes, then waits for its chunk). Throws
/// std::runtime_error when a chunk is lost or late (naming the client and the count), and
/// std::invalid_argument for bad options. Not thread-safe.
std::vector<LcmBenchRow> RunLcmBench(const LcmBenchOptions& options);

/// Prints the system-call costs, then the rows, as JSON lines or as a table.
void PrintLcmBench(const SyscallCost& cost, const std::vector<LcmBenchRow>& rows,
                   const std::string& url, bool json, std::ostream& out);

}  // namespace sgad
