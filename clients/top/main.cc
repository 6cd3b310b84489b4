// sgad-top: a live terminal view of every policy service and simulator client on the LCM
// network, refreshed once a second; plain lines (or JSON lines) when stdout is not a
// terminal.
//   sgad-top [--config FILE] [--set KEY=VALUE]... [--once S] [--json] [--plain]

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "clients/top/terminal.h"
#include "clients/top/top_config.h"
#include "clients/top/top_monitor.h"
#include "clients/top/top_view.h"
#include "common/config/cli.h"
#include "common/transport/transport.h"

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_resized = 0;
void OnStop(int) { g_stop = 1; }
void OnResize(int) { g_resized = 1; }

/// Installs the handlers without SA_RESTART, so a wait is interrupted at once.
void InstallSignals() {
  struct sigaction stop {};
  stop.sa_handler = OnStop;
  sigemptyset(&stop.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &stop, nullptr);
  struct sigaction resize {};
  resize.sa_handler = OnResize;
  sigemptyset(&resize.sa_mask);
  sigaction(SIGWINCH, &resize, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

using Clock = std::chrono::steady_clock;

std::chrono::milliseconds Until(Clock::time_point t, std::chrono::milliseconds cap) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(t - Clock::now());
  return std::clamp(left, std::chrono::milliseconds(0), cap);
}

Clock::duration Seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

/// Prints one snapshot as lines; false if stdout is gone.
bool PrintLines(const sgad::TopSnapshot& snapshot, bool json) {
  for (const std::string& line : json ? sgad::JsonLines(snapshot) : sgad::PlainLines(snapshot)) {
    std::cout << line << '\n';
  }
  std::cout.flush();
  return static_cast<bool>(std::cout);
}

/// The full-screen view until q, Ctrl-C or a signal. Log lines would tear the screen when
/// stderr is the same terminal: they are off meanwhile (the screen shows the counters).
void RunScreen(sgad::TopMonitor& monitor, const sgad::TopConfig& config) {
  const spdlog::level::level_enum log_level = spdlog::get_level();
  if (::isatty(STDERR_FILENO) == 1) spdlog::set_level(spdlog::level::off);
  struct LogBack {
    spdlog::level::level_enum level;
    ~LogBack() { spdlog::set_level(level); }
  } log_back{log_level};
  sgad::TerminalScreen screen(STDIN_FILENO, STDOUT_FILENO);
  auto next = Clock::now();
  bool redraw = true;
  while (!g_stop) {
    if (redraw || g_resized || Clock::now() >= next) {
      g_resized = 0;
      redraw = false;
      const sgad::TerminalSize size = sgad::QueryTerminalSize(STDOUT_FILENO);
      const sgad::TopSnapshot snapshot = monitor.Snapshot(sgad::NowUtime());
      if (!screen.Draw(sgad::ScreenFrame(sgad::RenderScreen(snapshot, size.columns, size.rows,
                                                            "q: quit")))) {
        break;  // the terminal is gone
      }
      next = Clock::now() + Seconds(config.refresh_s);
    }
    monitor.Poll(Until(next, std::chrono::milliseconds(50)));
    for (char key : screen.ReadKeys()) {
      if (key == 'q' || key == 'Q' || key == '\x03' || key == '\x04') g_stop = 1;
      if (key == '\x0c' || key == 'r') redraw = true;  // Ctrl-L, r: draw now
    }
  }
  screen.Restore();
}

/// Plain (or JSON) lines, every process once per refresh, until a signal.
void RunPlain(sgad::TopMonitor& monitor, const sgad::TopConfig& config, bool json) {
  auto next = Clock::now() + Seconds(config.refresh_s);
  while (!g_stop) {
    monitor.Poll(Until(next, std::chrono::milliseconds(100)));
    if (Clock::now() < next) continue;
    if (!PrintLines(monitor.Snapshot(sgad::NowUtime()), json)) return;
    next += Seconds(config.refresh_s);
    if (next < Clock::now()) next = Clock::now() + Seconds(config.refresh_s);
  }
}

}  // namespace

int main(int argc, char** argv) {
  sgad::Tool tool("sgad-top",
                  "sgad-top: a live view of every policy service and simulator client on the LCM "
                  "network (keys: q quit, r redraw)",
                  2);
  CLI::App& app = tool.app();
  double once_s = -1;
  bool json = false;
  bool plain = false;
  app.add_option("--once", once_s, "listen this many seconds, print one snapshot and exit")
      ->check(CLI::Range(0.0, 86400.0));
  app.add_flag("--json", json, "print JSON lines instead of the screen or plain lines");
  app.add_flag("--plain", plain, "print plain lines even on a terminal");
  return tool.Run(argc, argv, [&] {
    sgad::TopConfig config;
    if (sgad::LoadConfigOrPrint(tool.options(), &config)) return 0;
    sgad::Transport transport(config.lcm);
    sgad::TopMonitor monitor(config, transport);
    InstallSignals();
    const bool screen = !json && !plain && ::isatty(STDOUT_FILENO) == 1;
    if (once_s >= 0) {
      const auto deadline = Clock::now() + Seconds(once_s);
      while (!g_stop && Clock::now() < deadline) {
        monitor.Poll(Until(deadline, std::chrono::milliseconds(100)));
      }
      const sgad::TopSnapshot snapshot = monitor.Snapshot(sgad::NowUtime());
      if (!screen) return PrintLines(snapshot, json) ? 0 : 1;
      const sgad::TerminalSize size = sgad::QueryTerminalSize(STDOUT_FILENO);
      for (const std::string& line : sgad::RenderScreen(snapshot, size.columns, 100000, "")) {
        std::cout << line << '\n';
      }
      return 0;
    }
    if (screen) {
      RunScreen(monitor, config);
    } else {
      RunPlain(monitor, config, json);
    }
    return 0;
  });
}
