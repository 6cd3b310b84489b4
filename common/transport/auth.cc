#include "common/transport/auth.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <sodium.h>

#include "common/check/check.h"

namespace sgad {
namespace {

constexpr uint8_t kMagic[4] = {'s', 'g', 'A', '1'};
constexpr size_t kSignedTrailerBytes = 28;  // magic, session, seq, time: covered by the MAC
constexpr size_t kMacBytes = kAuthTrailerBytes - kSignedTrailerBytes;
static_assert(kMacBytes == crypto_generichash_BYTES, "the MAC is BLAKE2b-256");
static_assert(kAuthKeyBytes == crypto_generichash_KEYBYTES, "keys are 32 bytes");
/// Domain separation: a MAC of this scheme is never valid for another use of the key.
constexpr char kDomain[] = "selfgad lcm auth v1";

void InitSodium() {
  static const int ok = sodium_init();
  SGAD_DEMAND(ok >= 0);
}

void PutU64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

uint64_t GetU64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

/// The MAC of a payload on a channel with the signed part of its trailer.
void ComputeMac(const AuthKey& key, const std::string& channel, const uint8_t* payload, size_t size,
                const uint8_t* signed_trailer, uint8_t* mac) {
  crypto_generichash_state state;
  crypto_generichash_init(&state, key.bytes.data(), key.bytes.size(), kMacBytes);
  crypto_generichash_update(&state, reinterpret_cast<const uint8_t*>(kDomain), sizeof(kDomain));
  uint8_t len[8];
  PutU64(len, channel.size());
  crypto_generichash_update(&state, len, sizeof(len));
  crypto_generichash_update(&state, reinterpret_cast<const uint8_t*>(channel.data()), channel.size());
  PutU64(len, size);
  crypto_generichash_update(&state, len, sizeof(len));
  if (size > 0) crypto_generichash_update(&state, payload, size);
  crypto_generichash_update(&state, signed_trailer, kSignedTrailerBytes);
  crypto_generichash_final(&state, mac, kMacBytes);
}

std::string Trim(const std::string& s) {
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  const auto b = std::find_if(s.begin(), s.end(), not_space);
  const auto e = std::find_if(s.rbegin(), s.rend(), not_space).base();
  return b < e ? std::string(b, e) : std::string();
}

}  // namespace

AuthKey LoadAuthKey(const std::string& path) {
  InitSodium();
  SGAD_THROW_UNLESS(!path.empty(), "lcm.key_file is empty");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    SGAD_THROW(fmt::format("cannot read key file '{}': {}", path, std::strerror(errno)));
  }
  SGAD_THROW_UNLESS(S_ISREG(st.st_mode), fmt::format("key file '{}' is not a regular file", path));
  SGAD_THROW_UNLESS((st.st_mode & 077) == 0,
                    fmt::format("key file '{}' has mode {:04o}: a deployment key must not be readable "
                                "or writable by group or others (chmod 600 '{}')",
                                path, st.st_mode & 07777, path));
  std::ifstream in(path, std::ios::binary);
  SGAD_THROW_UNLESS(in.good(), fmt::format("cannot open key file '{}'", path));
  std::ostringstream text;
  text << in.rdbuf();
  std::string s = Trim(text.str());
  SGAD_THROW_UNLESS(s.size() <= 256, fmt::format("key file '{}' is not a key: {} bytes of text "
                                                 "(expected 64 hex digits or 44 base64 characters)",
                                                 path, s.size()));
  AuthKey key;
  size_t decoded = 0;
  const bool hex = s.size() == 2 * kAuthKeyBytes &&
                   std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isxdigit(c); });
  int rc = -1;
  if (hex) {
    rc = sodium_hex2bin(key.bytes.data(), key.bytes.size(), s.data(), s.size(), nullptr, &decoded, nullptr);
  } else {
    uint8_t buffer[192];
    rc = sodium_base642bin(buffer, sizeof(buffer), s.data(), s.size(), "\n\r ", &decoded, nullptr,
                           sodium_base64_VARIANT_ORIGINAL);
    if (rc == 0 && decoded == kAuthKeyBytes) std::memcpy(key.bytes.data(), buffer, kAuthKeyBytes);
    sodium_memzero(buffer, sizeof(buffer));
  }
  sodium_memzero(s.data(), s.size());
  SGAD_THROW_UNLESS(rc == 0 && decoded == kAuthKeyBytes,
                    fmt::format("key file '{}' does not hold a {}-byte key as 64 hex digits or base64 "
                                "(make one with sgad-keygen --out FILE)",
                                path, kAuthKeyBytes));
  return key;
}

void WriteAuthKeyFile(const std::string& path, bool overwrite) {
  InitSodium();
  SGAD_THROW_UNLESS(!path.empty(), "no key file path given");
  AuthKey key;
  randombytes_buf(key.bytes.data(), key.bytes.size());
  char hex[2 * kAuthKeyBytes + 1];
  sodium_bin2hex(hex, sizeof(hex), key.bytes.data(), key.bytes.size());
  sodium_memzero(key.bytes.data(), key.bytes.size());
  const int flags = O_WRONLY | O_CREAT | O_NOFOLLOW | O_CLOEXEC | (overwrite ? O_TRUNC : O_EXCL);
  const int fd = ::open(path.c_str(), flags, 0600);
  if (fd < 0) {
    sodium_memzero(hex, sizeof(hex));
    SGAD_THROW(fmt::format("cannot create key file '{}': {}{}", path, std::strerror(errno),
                           errno == EEXIST ? " (it exists; pass --force to replace it)" : ""));
  }
  // An existing file keeps its mode under O_TRUNC, and umask may widen nothing but can
  // narrow: set 0600 explicitly either way.
  bool ok = ::fchmod(fd, 0600) == 0;
  std::string line = std::string(hex) + "\n";
  sodium_memzero(hex, sizeof(hex));
  ok = ok && ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  sodium_memzero(line.data(), line.size());
  ok = ok && ::fsync(fd) == 0;
  const int saved = errno;
  ok = (::close(fd) == 0) && ok;
  SGAD_THROW_UNLESS(ok, fmt::format("cannot write key file '{}': {}", path, std::strerror(saved)));
}

const char* AuthRejectName(AuthReject reason) {
  switch (reason) {
    case AuthReject::kNone: return "none";
    case AuthReject::kMissing: return "missing";
    case AuthReject::kBadMac: return "bad_mac";
    case AuthReject::kReplayed: return "replayed";
    case AuthReject::kTooOld: return "too_old";
    case AuthReject::kClockSkew: return "clock_skew";
  }
  return "unknown";
}

void AuthCounts::Count(AuthReject reason) {
  switch (reason) {
    case AuthReject::kNone: break;
    case AuthReject::kMissing: ++missing; break;
    case AuthReject::kBadMac: ++bad_mac; break;
    case AuthReject::kReplayed: ++replayed; break;
    case AuthReject::kTooOld: ++too_old; break;
    case AuthReject::kClockSkew: ++clock_skew; break;
  }
}

int64_t AuthCounts::Of(AuthReject reason) const {
  switch (reason) {
    case AuthReject::kNone: return 0;
    case AuthReject::kMissing: return missing;
    case AuthReject::kBadMac: return bad_mac;
    case AuthReject::kReplayed: return replayed;
    case AuthReject::kTooOld: return too_old;
    case AuthReject::kClockSkew: return clock_skew;
  }
  return 0;
}

AuthCounts& AuthCounts::operator+=(const AuthCounts& o) {
  missing += o.missing;
  bad_mac += o.bad_mac;
  replayed += o.replayed;
  too_old += o.too_old;
  clock_skew += o.clock_skew;
  return *this;
}

AuthSealer::AuthSealer(const AuthKey& key) : key_(key), session_(0), next_seq_(0) {
  InitSodium();
  randombytes_buf(&session_, sizeof(session_));
}

AuthSealer::AuthSealer(const AuthKey& key, uint64_t session, int64_t first_seq)
    : key_(key), session_(session), next_seq_(first_seq) {
  InitSodium();
}

int64_t AuthSealer::Seal(const std::string& channel, const void* payload, size_t size,
                         int64_t send_utime, std::vector<uint8_t>& out) {
  const int64_t seq = next_seq_.fetch_add(1, std::memory_order_relaxed);
  out.resize(size + kAuthTrailerBytes);
  if (size > 0) std::memcpy(out.data(), payload, size);
  uint8_t* t = out.data() + size;
  std::memcpy(t, kMagic, sizeof(kMagic));
  PutU64(t + 4, session_);
  PutU64(t + 12, static_cast<uint64_t>(seq));
  PutU64(t + 20, static_cast<uint64_t>(send_utime));
  ComputeMac(key_, channel, out.data(), size, t, t + kSignedTrailerBytes);
  return seq;
}

bool HasAuthTrailer(const uint8_t* data, size_t size) {
  return size >= kAuthTrailerBytes && std::memcmp(data + size - kAuthTrailerBytes, kMagic, sizeof(kMagic)) == 0;
}

AuthVerifier::AuthVerifier(const AuthKey& key, int64_t max_clock_skew_us, int max_sessions)
    : key_(key), max_clock_skew_us_(max_clock_skew_us), max_sessions_(static_cast<size_t>(max_sessions)) {
  InitSodium();
  SGAD_THROW_UNLESS(max_clock_skew_us > 0,
                    fmt::format("auth: the clock skew bound must be > 0 us, not {}", max_clock_skew_us));
  SGAD_THROW_UNLESS(max_sessions >= 1,
                    fmt::format("auth: at least one session must be tracked, not {}", max_sessions));
}

AuthReject AuthVerifier::Open(const std::string& channel, const uint8_t* data, size_t size,
                              int64_t now_utime, size_t* payload_size, AuthTrailer* trailer) {
  if (!HasAuthTrailer(data, size)) return AuthReject::kMissing;
  const size_t n = size - kAuthTrailerBytes;
  const uint8_t* t = data + n;
  uint8_t mac[kMacBytes];
  ComputeMac(key_, channel, data, n, t, mac);
  if (crypto_verify_32(mac, t + kSignedTrailerBytes) != 0) return AuthReject::kBadMac;

  AuthTrailer f;
  f.session = GetU64(t + 4);
  f.seq = static_cast<int64_t>(GetU64(t + 12));
  f.utime = static_cast<int64_t>(GetU64(t + 20));
  // |now - utime| in unsigned arithmetic: no overflow for any authenticated time.
  const uint64_t skew = now_utime >= f.utime ? static_cast<uint64_t>(now_utime) - static_cast<uint64_t>(f.utime)
                                             : static_cast<uint64_t>(f.utime) - static_cast<uint64_t>(now_utime);
  if (skew > static_cast<uint64_t>(max_clock_skew_us_)) return AuthReject::kClockSkew;

  auto it = sessions_.find(f.session);
  if (it == sessions_.end()) {
    // A session we do not remember: it may be one we evicted, so only what it sent after
    // everything accepted from evicted sessions is new.
    if (f.utime <= eviction_floor_utime_) return AuthReject::kTooOld;
    if (sessions_.size() >= max_sessions_) {
      auto oldest = std::min_element(sessions_.begin(), sessions_.end(), [](const auto& a, const auto& b) {
        return a.second.last_heard < b.second.last_heard;
      });
      eviction_floor_utime_ = std::max(eviction_floor_utime_, oldest->second.max_utime);
      sessions_.erase(oldest);
      ++evictions_;
    }
    Session s;
    s.highest = f.seq;
    s.seen.set(0);
    s.max_utime = f.utime;
    s.last_heard = now_utime;
    sessions_.emplace(f.session, s);
  } else {
    Session& s = it->second;
    if (f.seq > s.highest) {
      const uint64_t ahead = static_cast<uint64_t>(f.seq) - static_cast<uint64_t>(s.highest);
      if (ahead >= static_cast<uint64_t>(kAuthReplayWindow)) {
        s.seen.reset();
      } else {
        s.seen <<= static_cast<size_t>(ahead);
      }
      s.seen.set(0);
      s.highest = f.seq;
    } else {
      const uint64_t behind = static_cast<uint64_t>(s.highest) - static_cast<uint64_t>(f.seq);
      if (behind >= static_cast<uint64_t>(kAuthReplayWindow)) return AuthReject::kTooOld;
      if (s.seen.test(static_cast<size_t>(behind))) return AuthReject::kReplayed;
      s.seen.set(static_cast<size_t>(behind));
    }
    s.max_utime = std::max(s.max_utime, f.utime);
    s.last_heard = now_utime;
  }
  if (payload_size) *payload_size = n;
  if (trailer) *trailer = f;
  return AuthReject::kNone;
}

}  // namespace sgad
