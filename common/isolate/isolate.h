#pragma once

// Runs a parser of untrusted files in a child process, so that a parser which crashes,
// corrupts memory or hangs on a damaged or crafted file ends only the child. The child
// (a fork of the caller) runs a function that returns bytes; the caller gets those bytes
// back, bounded in size and time, and decodes them with ByteReader, which checks every
// length before it reads. Used for the HDF5 readers: libhdf5 itself is not hardened
// against hostile files.
//
// Works on Linux (fork, pipe, poll, waitpid). In the child only the calling thread
// exists: the function must not wait on other threads, and must not log.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace sgad {

/// Bounds of one isolated call.
struct IsolationLimits {
  double timeout_s = 600.0;                  ///< wall time the child may take, seconds
  uint64_t max_result_bytes = 8ull << 30;    ///< largest result accepted, bytes
  uint64_t max_child_memory_bytes = 32ull << 30;  ///< address space the child may add,
                                                  ///< bytes (not applied under sanitizers)
};

/// How an isolated call failed.
enum class IsolationFailure {
  kThrew,      ///< the function threw; what() is its message, verbatim
  kCrashed,    ///< the child died (a signal, or a memory error a sanitizer caught)
  kTimedOut,   ///< the child ran past IsolationLimits::timeout_s and was killed
  kTooLarge,   ///< the result exceeded IsolationLimits::max_result_bytes
  kBroken,     ///< the child exited without a complete result, or fork/pipe failed
};

/// An isolated call that did not return a result. what() is the child's exception
/// message for kThrew, otherwise a sentence saying what happened to the child.
class IsolationError : public std::runtime_error {
 public:
  /// An error of kind `failure` with message `what`.
  IsolationError(IsolationFailure failure, const std::string& what)
      : std::runtime_error(what), failure_(failure) {}
  /// What went wrong.
  IsolationFailure failure() const { return failure_; }

 private:
  IsolationFailure failure_;
};

/// Runs `fn` in a forked child and returns the bytes it returned. Throws IsolationError:
/// kThrew with the message of any std::exception `fn` threw, or another kind when the
/// child crashed, hung, sent too much or nothing. The child's crash never reaches the
/// caller. Thread-safe (each call has its own child); the caller's other threads keep
/// running.
std::string RunIsolated(const std::function<std::string()>& fn, const IsolationLimits& limits = {});

/// Appends plain values to a byte string, for a result RunIsolated carries back.
/// Not thread-safe.
class ByteWriter {
 public:
  /// Appends a 64-bit unsigned integer (little-endian).
  void U64(uint64_t v);
  /// Appends a 64-bit signed integer.
  void I64(int64_t v) { U64(static_cast<uint64_t>(v)); }
  /// Appends a length-prefixed string.
  void Str(const std::string& s);
  /// Appends `n` doubles, raw (their bit patterns survive).
  void F64s(const double* data, size_t n);
  /// Appends `n` floats, raw.
  void F32s(const float* data, size_t n);
  /// The bytes written so far, moved out.
  std::string Take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads what a ByteWriter wrote, checking that every value lies inside the bytes; a read
/// past the end throws std::runtime_error naming `what`. Not thread-safe.
class ByteReader {
 public:
  /// A reader of `bytes` (kept by reference: it must outlive the reader).
  ByteReader(const std::string& bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}
  /// Reads a 64-bit unsigned integer.
  uint64_t U64();
  /// Reads a 64-bit signed integer.
  int64_t I64() { return static_cast<int64_t>(U64()); }
  /// Reads a count that must be at most `max`.
  uint64_t Count(uint64_t max, const char* name);
  /// Reads a string of at most `max_size` bytes.
  std::string Str(uint64_t max_size);
  /// Reads `n` doubles into `out`.
  void F64s(double* out, size_t n);
  /// Reads `n` floats into `out`.
  void F32s(float* out, size_t n);
  /// Throws unless at least `n` bytes are left: call before allocating for what follows.
  void Need(uint64_t n) const;
  /// Throws unless every byte was read.
  void ExpectEnd() const;

 private:
  const char* Take(uint64_t n);
  const std::string& bytes_;
  std::string what_;
  uint64_t pos_ = 0;
};

}  // namespace sgad
