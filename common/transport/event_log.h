#pragma once

// LCM's own event-log format (what lcm-logger writes and lcm-logplayer replays), so a
// recorded session can be replayed into fresh processes.

#include <cstddef>
#include <cstdint>
#include <string>

namespace sgad {

/// Appends LCM events to a log file, flushing after each, so a crash loses at most the
/// event being written. Not thread-safe.
class EventLogWriter {
 public:
  /// Creates (truncates) `path`. Throws TransportError naming the path on failure.
  explicit EventLogWriter(const std::string& path);
  ~EventLogWriter();
  EventLogWriter(const EventLogWriter&) = delete;
  EventLogWriter& operator=(const EventLogWriter&) = delete;

  /// Appends one event received on `channel` at `utime` (microseconds since the Unix
  /// epoch). Throws TransportError if the write fails.
  void Write(const std::string& channel, const uint8_t* data, size_t size, int64_t utime);
  /// Events written so far.
  int64_t events() const { return events_; }

 private:
  std::string path_;
  void* log_ = nullptr;  // lcm_eventlog_t*, owned; opaque so LCM stays out of this header
  int64_t events_ = 0;
};

}  // namespace sgad
