#pragma once

// Schema check of encoded LCM messages, run before the generated decoder sees the bytes.
// The schema of every sgad message type (field kinds, array lengths, caps) is generated
// at build time from the lcmtypes/*.lcm files: every string and every integer field used
// as an array length carries a "// cap: N" comment there. A message passes only if its
// fingerprint matches, every length is 0..cap and fits in the bytes left (64-bit
// arithmetic), every string ends in its NUL, and no bytes trail the message. So the
// decoder never allocates more than the packet justifies.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sgad {

/// Why a message failed the schema check.
struct WireProblem {
  /// Stable reason for counting and logging once: "<type>.<field>: <kind>", with no values
  /// taken from the bytes (so hostile input cannot grow a set of keys without bound).
  std::string key;
  /// Full description naming the field and the offending value, for the log.
  std::string message;
};

/// Checks that `data[0..size)` is exactly one encoded message of the sgad LCM type
/// `type_name` (lcm-gen's getTypeName(), e.g. "observation_t") whose fingerprint is
/// `hash` (lcm-gen's getHash()). Returns true if it is; otherwise fills `problem` (if not
/// null) and returns false. Never throws for any bytes; throws std::logic_error for a
/// type that has no generated schema (a bug, not input). Thread-safe.
bool CheckWire(const uint8_t* data, size_t size, int64_t hash, const char* type_name,
               WireProblem* problem = nullptr);

/// One length in an encoded message: a string's length prefix or an integer field that
/// sizes an array.
struct WireLength {
  std::string field;  ///< dotted field path, e.g. "sampler.name"
  size_t offset;      ///< byte offset of the big-endian value in the message
  int bytes;          ///< its width, bytes (4 for string prefixes)
  int64_t value;      ///< its value (strings: length including the NUL)
  bool is_string;     ///< true for a string's length prefix
};

/// The lengths of a message that passes CheckWire, in wire order (for tests and fuzzing:
/// patching them gives hostile variants). Throws std::invalid_argument if the message does
/// not pass. Thread-safe.
std::vector<WireLength> WireLengths(const uint8_t* data, size_t size, int64_t hash, const char* type_name);

/// Empty if every array of `msg` (an sgad LCM message, nested structs included) holds
/// exactly as many entries as the length field that sizes it on the wire; otherwise a
/// description naming the first that does not, e.g. "policy_status_t.client_delay_steps:
/// 0 entries where num_clients says 2". The generated encoder trusts the length fields
/// (it reads that many entries), so a message that fails must not be encoded. Defined
/// (explicitly instantiated) for every sgad message type. Thread-safe.
template <typename Msg>
std::string WireSizeProblem(const Msg& msg);

/// True if `type_name` has a generated wire schema. Thread-safe.
bool HasWireSchema(const char* type_name);

/// The cap of field `field` of `type_name` from its .lcm comment: the most characters of
/// a string, or the largest value of a length field; -1 if the field has none. Throws
/// std::out_of_range for an unknown type or field. Thread-safe.
int64_t WireCap(const char* type_name, const char* field);

}  // namespace sgad
