#pragma once

// The authentication benchmark of sgad-bench: the cost per message of sealing
// (trailer + MAC) and of opening (MAC, clock and replay window) at several message
// sizes, and the same through a Transport over memq with and without a key. Times are
// the measuring thread's CPU time (LCM's memq dispatch runs on it), so other load on the
// machine does not inflate them.

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

namespace sgad {

/// What to measure.
struct AuthBenchOptions {
  /// Payload sizes, bytes (an observation of PushT is ~200 B, a chunk ~500 B).
  std::vector<int> sizes = {64, 256, 512, 1024, 4096};
  int messages = 20000;  ///< timed messages per size and measurement
};

/// One measured size.
struct AuthBenchRow {
  int bytes = 0;                    ///< payload size, bytes
  double seal_us = 0;               ///< sender: trailer and MAC, microseconds per message
  double open_us = 0;               ///< receiver: MAC, clock and window, microseconds per message
  double transport_plain_us = 0;    ///< memq publish + dispatch without a key, us per message
  double transport_keyed_us = 0;    ///< the same with a key, us per message
  /// One JSON line: bench "auth", bytes, seal_us, open_us, total_us (seal + open),
  /// transport_plain_us, transport_keyed_us, overhead_us (keyed - plain).
  std::string ToJson() const;
};

/// Runs the benchmark in-process (memq; no network). Throws std::invalid_argument for
/// empty sizes or a message count < 1. Not thread-safe.
std::vector<AuthBenchRow> RunAuthBench(const AuthBenchOptions& options);

/// Prints rows as JSON lines or as a table.
void PrintAuthBench(const std::vector<AuthBenchRow>& rows, bool json, std::ostream& out);

}  // namespace sgad
