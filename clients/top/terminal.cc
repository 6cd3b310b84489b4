#include "clients/top/terminal.h"

#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>

#include "common/check/check.h"

namespace sgad {
namespace {

/// Alternate screen on, cursor hidden, screen cleared.
constexpr const char* kEnter = "\x1b[?1049h\x1b[?25l\x1b[H\x1b[2J";
/// Cursor shown, alternate screen off.
constexpr const char* kLeave = "\x1b[?25h\x1b[?1049l";

bool WriteAll(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        pollfd p{fd, POLLOUT, 0};
        ::poll(&p, 1, 100);
        continue;
      }
      return false;
    }
    data += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

bool WriteAll(int fd, const std::string& s) { return WriteAll(fd, s.data(), s.size()); }

}  // namespace

TerminalSize QueryTerminalSize(int fd, TerminalSize fallback) {
  winsize ws{};
  if (::ioctl(fd, TIOCGWINSZ, &ws) != 0 || ws.ws_col == 0 || ws.ws_row == 0) return fallback;
  return {ws.ws_col, ws.ws_row};
}

TerminalScreen::TerminalScreen(int in_fd, int out_fd) : in_fd_(in_fd), out_fd_(out_fd) {
  SGAD_THROW_UNLESS(::isatty(out_fd_) == 1, "sgad-top: the full-screen view needs a terminal on its output");
  if (::isatty(in_fd_) == 1 && ::tcgetattr(in_fd_, &saved_) == 0) {
    termios raw = saved_;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO | ISIG | IEXTEN);
    raw.c_iflag &= ~static_cast<tcflag_t>(IXON | ICRNL);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    input_raw_ = ::tcsetattr(in_fd_, TCSAFLUSH, &raw) == 0;
  }
  active_ = true;
  WriteAll(out_fd_, kEnter);
}

TerminalScreen::~TerminalScreen() { Restore(); }

bool TerminalScreen::Draw(const std::string& frame) { return WriteAll(out_fd_, frame); }

std::string TerminalScreen::ReadKeys() {
  std::string keys;
  while (input_open_) {
    pollfd p{in_fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, 0);
    if (ready <= 0) break;
    if (p.revents & (POLLERR | POLLNVAL)) {
      input_open_ = false;
      break;
    }
    char buffer[64];
    const ssize_t n = ::read(in_fd_, buffer, sizeof(buffer));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {  // closed input (or an error): keys can no longer arrive
      if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) input_open_ = false;
      break;
    }
    keys.append(buffer, static_cast<size_t>(n));
  }
  return keys;
}

void TerminalScreen::Restore() {
  if (!active_) return;
  active_ = false;
  WriteAll(out_fd_, kLeave);
  if (input_raw_) {
    ::tcsetattr(in_fd_, TCSAFLUSH, &saved_);
    input_raw_ = false;
  }
}

}  // namespace sgad
