#include "common/transport/event_log.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <lcm/eventlog.h>

#include "common/transport/transport.h"

namespace sgad {

EventLogWriter::EventLogWriter(const std::string& path) : path_(path) {
  log_ = lcm_eventlog_create(path.c_str(), "w");
  if (!log_) {
    throw TransportError("cannot create LCM event log '" + path + "': " + std::strerror(errno));
  }
}

EventLogWriter::~EventLogWriter() {
  if (log_) lcm_eventlog_destroy(static_cast<lcm_eventlog_t*>(log_));
}

void EventLogWriter::Write(const std::string& channel, const uint8_t* data, size_t size,
                           int64_t utime) {
  auto* log = static_cast<lcm_eventlog_t*>(log_);
  lcm_eventlog_event_t event;
  event.eventnum = events_;
  event.timestamp = utime;
  event.channellen = static_cast<int32_t>(channel.size());
  event.datalen = static_cast<int32_t>(size);
  event.channel = const_cast<char*>(channel.c_str());
  event.data = const_cast<uint8_t*>(data);
  if (lcm_eventlog_write_event(log, &event) != 0 || std::fflush(log->f) != 0) {
    throw TransportError("cannot write LCM event log '" + path_ + "'");
  }
  ++events_;
}

}  // namespace sgad
