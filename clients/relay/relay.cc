#include "clients/relay/relay.h"

#include <stdexcept>
#include <thread>

#include "common/check/check.h"

namespace sgad {
namespace {

/// FNV-1a 64 of a channel name and the bytes sent on it.
uint64_t Fingerprint(const std::string& channel, const uint8_t* data, size_t size) {
  uint64_t h = 14695981039346656037ull;
  const auto mix = [&h](uint8_t b) {
    h ^= b;
    h *= 1099511628211ull;
  };
  for (char c : channel) mix(static_cast<uint8_t>(c));
  mix(0);
  for (size_t i = 0; i < size; ++i) mix(data[i]);
  return h;
}

}  // namespace

Relay::Relay(std::vector<Transport*> ports, double loss, uint64_t seed,
             std::chrono::microseconds delay, size_t max_delayed)
    : ports_(std::move(ports)), loss_(loss), delay_(delay), max_delayed_(max_delayed), rng_(seed) {
  SGAD_THROW_UNLESS(ports_.size() >= 2, "relay: needs at least two ports");
  SGAD_THROW_UNLESS(loss_ >= 0.0 && loss_ <= 1.0, "relay: loss must be in [0, 1]");
  SGAD_THROW_UNLESS(delay_.count() >= 0, "relay: delay must not be negative");
  SGAD_THROW_UNLESS(max_delayed_ >= 1, "relay: max_delayed must be at least 1");
  expected_echoes_.resize(ports_.size());
  SubscribeOptions any;
  any.regex = true;
  any.queue_capacity = 10000;  // the hub must not be where messages are lost unseeded
  for (size_t i = 0; i < ports_.size(); ++i) {
    subs_.push_back(ports_[i]->SubscribeRaw(
        ".*", [this, i](const uint8_t* data, size_t size, const MessageInfo& info) { Heard(i, data, size, info); },
        any));
  }
}

Relay::~Relay() {
  for (size_t i = 0; i < ports_.size(); ++i) ports_[i]->Unsubscribe(subs_[i]);
}

void Relay::Heard(size_t port, const uint8_t* data, size_t size, const MessageInfo& info) {
  const uint64_t h = Fingerprint(info.channel, data, size);
  auto& echoes = expected_echoes_[port];
  const auto it = echoes.find(h);
  if (it != echoes.end()) {  // our own copy, back from the port we sent it to
    if (--it->second == 0) echoes.erase(it);
    ++stats_.echoes;
    return;
  }
  ++stats_.received;
  const auto due = std::chrono::steady_clock::now() + delay_;
  for (size_t j = 0; j < ports_.size(); ++j) {
    if (j == port) continue;
    if (uniform_(rng_) < loss_) {
      ++stats_.dropped;
      continue;
    }
    Copy c{due, j, info.channel, std::vector<uint8_t>(data, data + size)};
    if (delay_.count() == 0) {
      Send(c);
    } else {
      if (delayed_.size() >= max_delayed_) {  // bounded memory: the oldest goes now
        Send(delayed_.front());
        delayed_.pop_front();
        ++stats_.early;
      }
      delayed_.push_back(std::move(c));
    }
  }
}

void Relay::Send(const Copy& c) {
  ++expected_echoes_[c.port][Fingerprint(c.channel, c.bytes.data(), c.bytes.size())];
  ports_[c.port]->PublishRaw(c.channel, c.bytes.data(), c.bytes.size());
  ++stats_.forwarded;
}

void Relay::SendDue() {
  const auto now = std::chrono::steady_clock::now();
  while (!delayed_.empty() && delayed_.front().due <= now) {
    Send(delayed_.front());
    delayed_.pop_front();
  }
}

int Relay::Pump(std::chrono::milliseconds timeout) {
  const int64_t before = stats_.received;
  const auto end = std::chrono::steady_clock::now() + timeout;
  // Polls every port without blocking on any one of them, so no port waits behind another.
  do {
    int handled = 0;
    for (Transport* t : ports_) handled += t->Handle(std::chrono::milliseconds(0));
    SendDue();
    if (handled == 0) std::this_thread::sleep_for(std::chrono::microseconds(500));
  } while (std::chrono::steady_clock::now() < end);
  return static_cast<int>(stats_.received - before);
}

}  // namespace sgad
