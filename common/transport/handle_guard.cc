#include "common/transport/handle_guard.h"

#include <spdlog/spdlog.h>

namespace sgad {

int HandleSurviving(Transport& transport, std::chrono::milliseconds timeout, const std::string& who,
                    HandlerErrorCount* errors, int max_messages) {
  try {
    return transport.Handle(timeout, max_messages);
  } catch (const HandlerError& e) {
    const int64_t n = errors ? ++errors->count : 1;
    if (n <= 10 || n % 1000 == 0) {
      spdlog::error("{}: {} (handler error {}, survived)", who, e.what(), n);
    }
    return 1;
  }
}

}  // namespace sgad
