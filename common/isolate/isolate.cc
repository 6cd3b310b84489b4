#include "common/isolate/isolate.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>

#include <fmt/format.h>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SGAD_ISOLATE_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define SGAD_ISOLATE_SANITIZED 1
#endif
#endif

// Present when the program runs under a sanitizer runtime (ASan, UBSan, ...): lets the
// child replace whatever the program asked the runtime to do when it reports an error
// (a fuzzer, for one, records the input and exits) with a plain exit.
extern "C" void __sanitizer_set_death_callback(void (*callback)(void)) __attribute__((weak));

namespace sgad {
namespace {

/// The child's exit status after a sanitizer report.
constexpr int kSanitizerExit = 86;
/// The longest message of a child's exception that is carried back, bytes.
constexpr uint64_t kMaxMessageBytes = 64 * 1024;
/// The header of a child's answer: one status byte, then the payload's length.
constexpr size_t kHeaderBytes = 9;

extern "C" void ExitAfterSanitizerReport() { _exit(kSanitizerExit); }

/// Writes all of `data`; false if the pipe broke.
bool WriteAll(int fd, const char* data, size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

/// The child: run `fn`, send status, length and payload, exit without running any of the
/// parent's destructors or atexit handlers.
[[noreturn]] void RunChild(int fd, const std::function<std::string()>& fn, const IsolationLimits& limits) {
  if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(&ExitAfterSanitizerReport);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  // No handler of the parent's (a test framework's, a fuzzer's, a sanitizer's) runs here:
  // a fault ends the child at once and the parent reports the signal.
  for (int sig : {SIGINT, SIGTERM, SIGPIPE, SIGHUP, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP}) {
    ::signal(sig, SIG_DFL);
  }
  struct rlimit no_core = {0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
#ifndef SGAD_ISOLATE_SANITIZED
  // Bound what the parser may allocate: the address space mapped now plus the budget.
  if (std::FILE* statm = std::fopen("/proc/self/statm", "r")) {
    unsigned long long pages = 0;
    if (std::fscanf(statm, "%llu", &pages) == 1) {
      const unsigned long long now = pages * static_cast<unsigned long long>(::sysconf(_SC_PAGESIZE));
      struct rlimit as = {now + limits.max_child_memory_bytes, now + limits.max_child_memory_bytes};
      ::setrlimit(RLIMIT_AS, &as);
    }
    std::fclose(statm);
  }
#else
  (void)limits;
#endif
  char status = 'R';
  std::string payload;
  try {
    payload = fn();
  } catch (const std::exception& e) {
    status = 'E';
    payload = e.what();
  } catch (...) {
    status = 'E';
    payload = "an exception that is not a std::exception";
  }
  if (status == 'E' && payload.size() > kMaxMessageBytes) payload.resize(kMaxMessageBytes);
  char header[kHeaderBytes];
  header[0] = status;
  uint64_t n = payload.size();
  for (int i = 0; i < 8; ++i) header[1 + i] = static_cast<char>((n >> (8 * i)) & 0xff);
  const bool sent = WriteAll(fd, header, kHeaderBytes) && WriteAll(fd, payload.data(), payload.size());
  _exit(sent ? 0 : 1);
}

std::string SignalName(int sig) {
  const char* name = sigabbrev_np(sig);
  return name ? fmt::format("SIG{}", name) : fmt::format("signal {}", sig);
}

/// Reaps `pid` (retrying on EINTR); its wait status.
int Reap(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace

std::string RunIsolated(const std::function<std::string()>& fn, const IsolationLimits& limits) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw IsolationError(IsolationFailure::kBroken,
                         fmt::format("cannot create a pipe for the isolated reader: {}", std::strerror(errno)));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw IsolationError(IsolationFailure::kBroken,
                         fmt::format("cannot start the isolated reader (fork): {}", std::strerror(err)));
  }
  if (pid == 0) {
    ::close(fds[0]);
    RunChild(fds[1], fn, limits);
  }
  ::close(fds[1]);
  const int fd = fds[0];

  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(limits.timeout_s));
  std::string header, payload;
  uint64_t expected = 0;
  bool have_header = false;
  IsolationFailure failure = IsolationFailure::kBroken;
  std::string problem;
  char buf[1 << 16];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) {
      failure = IsolationFailure::kTimedOut;
      problem = fmt::format("the isolated reader took longer than {} s and was stopped", limits.timeout_s);
      break;
    }
    struct pollfd p = {fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (ready < 0 && errno != EINTR) {
      problem = fmt::format("waiting for the isolated reader: {}", std::strerror(errno));
      break;
    }
    if (ready <= 0) continue;
    const ssize_t r = ::read(fd, buf, sizeof buf);
    if (r < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      problem = fmt::format("reading from the isolated reader: {}", std::strerror(errno));
      break;
    }
    if (r == 0) break;  // the child closed its end: done or dead
    size_t used = 0;
    if (!have_header) {
      used = std::min(static_cast<size_t>(r), kHeaderBytes - header.size());
      header.append(buf, used);
      if (header.size() == kHeaderBytes) {
        have_header = true;
        for (int i = 0; i < 8; ++i) expected |= static_cast<uint64_t>(static_cast<unsigned char>(header[1 + i])) << (8 * i);
        const uint64_t cap = header[0] == 'E' ? kMaxMessageBytes : limits.max_result_bytes;
        if ((header[0] != 'R' && header[0] != 'E') || expected > cap) {
          failure = header[0] == 'R' ? IsolationFailure::kTooLarge : IsolationFailure::kBroken;
          problem = header[0] == 'R'
                        ? fmt::format("the isolated reader's result of {} bytes exceeds the limit of {} bytes",
                                      expected, limits.max_result_bytes)
                        : "the isolated reader sent a malformed answer";
          break;
        }
        payload.reserve(static_cast<size_t>(std::min<uint64_t>(expected, 64ull << 20)));
      }
    }
    const size_t rest = static_cast<size_t>(r) - used;
    if (rest > 0) {
      if (payload.size() + rest > expected) {
        problem = "the isolated reader sent more than it announced";
        break;
      }
      payload.append(buf + used, rest);
    }
  }
  ::close(fd);
  const bool complete = problem.empty() && have_header && payload.size() == expected;
  if (!complete) ::kill(pid, SIGKILL);
  const int status = Reap(pid);
  if (WIFSIGNALED(status) && problem.empty()) {
    throw IsolationError(IsolationFailure::kCrashed,
                         fmt::format("the reader crashed ({}) on this input", SignalName(WTERMSIG(status))));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == kSanitizerExit && problem.empty()) {
    throw IsolationError(IsolationFailure::kCrashed,
                         "the reader crashed on this input (a memory error the sanitizer reported)");
  }
  if (!problem.empty()) throw IsolationError(failure, problem);
  if (!complete || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw IsolationError(IsolationFailure::kBroken,
                         fmt::format("the isolated reader ended without a complete answer (exit status {})",
                                     WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  }
  if (header[0] == 'E') throw IsolationError(IsolationFailure::kThrew, payload);
  return payload;
}

void ByteWriter::U64(uint64_t v) {
  char b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<char>((v >> (8 * i)) & 0xff);
  bytes_.append(b, 8);
}

void ByteWriter::Str(const std::string& s) {
  U64(s.size());
  bytes_ += s;
}

void ByteWriter::F64s(const double* data, size_t n) {
  if (n == 0) return;
  bytes_.append(reinterpret_cast<const char*>(data), n * sizeof(double));
}

void ByteWriter::F32s(const float* data, size_t n) {
  if (n == 0) return;
  bytes_.append(reinterpret_cast<const char*>(data), n * sizeof(float));
}

const char* ByteReader::Take(uint64_t n) {
  if (n > bytes_.size() - pos_) {
    throw std::runtime_error(fmt::format("{}: truncated (wanted {} bytes at offset {} of {})", what_, n,
                                         pos_, bytes_.size()));
  }
  const char* p = bytes_.data() + pos_;
  pos_ += n;
  return p;
}

uint64_t ByteReader::U64() {
  const char* p = Take(8);
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

uint64_t ByteReader::Count(uint64_t max, const char* name) {
  const uint64_t n = U64();
  if (n > max) throw std::runtime_error(fmt::format("{}: {} {} exceeds {}", what_, name, n, max));
  return n;
}

std::string ByteReader::Str(uint64_t max_size) {
  const uint64_t n = Count(max_size, "string length");
  return std::string(Take(n), n);
}

void ByteReader::F64s(double* out, size_t n) {
  if (n > std::numeric_limits<uint64_t>::max() / sizeof(double)) Take(std::numeric_limits<uint64_t>::max());
  const char* p = Take(n * sizeof(double));
  if (n > 0) std::memcpy(out, p, n * sizeof(double));
}

void ByteReader::F32s(float* out, size_t n) {
  if (n > std::numeric_limits<uint64_t>::max() / sizeof(float)) Take(std::numeric_limits<uint64_t>::max());
  const char* p = Take(n * sizeof(float));
  if (n > 0) std::memcpy(out, p, n * sizeof(float));
}

void ByteReader::Need(uint64_t n) const {
  if (n > bytes_.size() - pos_) {
    throw std::runtime_error(fmt::format("{}: truncated ({} bytes announced at offset {} of {})", what_, n,
                                         pos_, bytes_.size()));
  }
}

void ByteReader::ExpectEnd() const {
  if (pos_ != bytes_.size()) {
    throw std::runtime_error(fmt::format("{}: {} bytes left over", what_, bytes_.size() - pos_));
  }
}

}  // namespace sgad
