// sgad-top's terminal handling on a pseudo-terminal: size, input mode, escapes, restore.

#include "clients/top/terminal.h"

#include <pty.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <string>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

/// A pseudo-terminal pair of 100 x 30 characters, closed at the end.
struct Pty {
  Pty() {
    winsize ws{};
    ws.ws_col = 100;
    ws.ws_row = 30;
    REQUIRE(openpty(&master, &slave, nullptr, nullptr, &ws) == 0);
  }
  ~Pty() {
    close(master);
    close(slave);
  }
  /// Everything the master can read now.
  std::string Drain() const {
    std::string out;
    for (;;) {
      pollfd p{master, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) break;
      char buffer[256];
      const ssize_t n = read(master, buffer, sizeof(buffer));
      if (n <= 0) break;
      out.append(buffer, static_cast<size_t>(n));
    }
    return out;
  }
  int master = -1;
  int slave = -1;
};

}  // namespace

TEST_CASE("the terminal's size comes from TIOCGWINSZ, a non-terminal gets the fallback", "[top]") {
  Pty pty;
  const TerminalSize size = QueryTerminalSize(pty.slave);
  CHECK(size.columns == 100);
  CHECK(size.rows == 30);
  int pipe_fds[2];
  REQUIRE(pipe(pipe_fds) == 0);
  const TerminalSize fallback = QueryTerminalSize(pipe_fds[1], {33, 11});
  CHECK(fallback.columns == 33);
  CHECK(fallback.rows == 11);
  CHECK_THROWS_WITH(TerminalScreen(pipe_fds[0], pipe_fds[1]), Catch::Contains("needs a terminal"));
  close(pipe_fds[0]);
  close(pipe_fds[1]);
}

TEST_CASE("a screen session takes raw keys and puts the terminal back as it was", "[top]") {
  Pty pty;
  termios before{};
  REQUIRE(tcgetattr(pty.slave, &before) == 0);
  REQUIRE((before.c_lflag & ICANON) != 0);
  {
    TerminalScreen screen(pty.slave, pty.slave);
    termios during{};
    REQUIRE(tcgetattr(pty.slave, &during) == 0);
    CHECK((during.c_lflag & (ICANON | ECHO | ISIG)) == 0);
    CHECK(pty.Drain().find("\x1b[?1049h\x1b[?25l") == 0);  // alternate screen, cursor hidden
    CHECK(screen.ReadKeys().empty());
    // Keys arrive one byte at a time, without a newline and without echo; Ctrl-C is a byte.
    REQUIRE(write(pty.master, "q\x03", 2) == 2);
    std::string keys;
    for (int i = 0; i < 50 && keys.size() < 2; ++i) {
      keys += screen.ReadKeys();
      usleep(2000);
    }
    CHECK(keys == "q\x03");
    CHECK(screen.Draw("frame"));
    CHECK(pty.Drain() == "frame");
  }
  termios after{};
  REQUIRE(tcgetattr(pty.slave, &after) == 0);
  CHECK(after.c_lflag == before.c_lflag);
  CHECK(after.c_iflag == before.c_iflag);
  CHECK(after.c_cc[VMIN] == before.c_cc[VMIN]);
  CHECK(pty.Drain() == "\x1b[?25h\x1b[?1049l");  // cursor shown, main screen
}

}  // namespace sgad
