#pragma once

// One Transport::Handle call that no handler can end a process with: a HandlerError (a
// handler threw something other than DecodeError) is counted and logged with its channel,
// then the loop goes on. Decode errors never get here (the transport counts them).

#include <chrono>
#include <cstdint>
#include <string>

#include "common/transport/transport.h"

namespace sgad {

/// Counts handler errors survived by HandleSurviving, and limits their log lines: the
/// first ten are logged, then every thousandth. One thread.
struct HandlerErrorCount {
  int64_t count = 0;  ///< handler errors survived so far
};

/// Runs transport.Handle(timeout, max_messages). If a handler threw, logs the error (its
/// channel and reason, prefixed by `who`), adds it to `errors`, and returns 1 (a message
/// was taken); messages behind it stay queued for the next call. Other transport errors
/// (TransportError) propagate. Thread-safety as Transport::Handle.
int HandleSurviving(Transport& transport, std::chrono::milliseconds timeout, const std::string& who,
                    HandlerErrorCount* errors, int max_messages = 1000);

}  // namespace sgad
