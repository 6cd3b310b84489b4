#pragma once

// The terminal under sgad-top's full-screen view: its size (TIOCGWINSZ), an alternate
// screen with the cursor hidden, and keys read one at a time without echo. Everything
// it changes is put back by Restore() (and by the destructor), so the shell gets its
// terminal back as it was: input mode, cursor, main screen.

#include <string>

#include <termios.h>

namespace sgad {

/// A terminal's size, characters.
struct TerminalSize {
  int columns = 80;  ///< characters per line
  int rows = 24;     ///< lines
};

/// The size of the terminal on `fd` (TIOCGWINSZ), or `fallback` when `fd` is not a
/// terminal or reports 0. Thread-safe.
TerminalSize QueryTerminalSize(int fd, TerminalSize fallback = {});

/// A full-screen session on a terminal: the constructor switches `out_fd` to the
/// alternate screen with the cursor hidden and, when `in_fd` is a terminal, its input to
/// non-canonical mode without echo or signal keys (Ctrl-C arrives as byte 3). Not
/// thread-safe; one per terminal.
class TerminalScreen {
 public:
  /// Takes over the terminal. Throws std::invalid_argument if `out_fd` is not a terminal.
  TerminalScreen(int in_fd, int out_fd);
  /// Restore().
  ~TerminalScreen();
  TerminalScreen(const TerminalScreen&) = delete;
  TerminalScreen& operator=(const TerminalScreen&) = delete;

  /// Writes one frame (see ScreenFrame) in one go. Returns false if the write failed.
  bool Draw(const std::string& frame);
  /// The key bytes waiting on the input, without blocking ("" if none, or the input is
  /// closed).
  std::string ReadKeys();
  /// Puts the terminal back: input mode as it was, cursor shown, main screen. Idempotent.
  void Restore();

 private:
  int in_fd_;
  int out_fd_;
  bool input_raw_ = false;
  bool input_open_ = true;
  bool active_ = false;
  termios saved_{};
};

}  // namespace sgad
