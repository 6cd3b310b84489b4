// sgad-top in a pseudo-terminal against a live session (a policy service, a lockstep and
// a realtime simulator) over udpm in a private network namespace: the screen shows the
// policy and both simulators with plausible numbers, and q, Ctrl-C and SIGTERM each end it
// with exit code 0 and the terminal as it was. Also its --once --json lines.

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <catch2/catch.hpp>

#include "common/json/json.h"
#include "tests/support/netns_lab.h"
#include "tests/support/tiny_checkpoint.h"

namespace sgad::testing {
namespace {

using Clock = std::chrono::steady_clock;

/// A process on its own pseudo-terminal (its controlling terminal, as from a shell).
/// Killed at the end if still running. Not thread-safe.
class PtyProcess {
 public:
  PtyProcess(const std::vector<std::string>& argv, int columns, int rows) {
    winsize ws{};
    ws.ws_col = static_cast<unsigned short>(columns);
    ws.ws_row = static_cast<unsigned short>(rows);
    REQUIRE(openpty(&master_, &slave_, nullptr, nullptr, &ws) == 0);
    REQUIRE(tcgetattr(slave_, &before_) == 0);
    pid_ = fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      setsid();
      ioctl(slave_, TIOCSCTTY, 0);
      dup2(slave_, STDIN_FILENO);
      dup2(slave_, STDOUT_FILENO);
      dup2(slave_, STDERR_FILENO);
      close(master_);
      close(slave_);
      setenv("TERM", "xterm", 1);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  }
  ~PtyProcess() {
    if (running_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    close(master_);
    close(slave_);
  }

  /// Reads the terminal's output for `d`.
  void ReadFor(std::chrono::milliseconds d) {
    const auto end = Clock::now() + d;
    while (Clock::now() < end) ReadSome(20);
  }
  /// Types `keys`.
  void Send(const std::string& keys) { REQUIRE(write(master_, keys.data(), keys.size()) == static_cast<ssize_t>(keys.size())); }
  /// Sends `signal` to the process.
  void Signal(int signal) { kill(pid_, signal); }
  /// Waits up to `timeout` for the exit, reading the output meanwhile: the exit code,
  /// 128 + signal if killed, -1 on timeout.
  int Wait(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end) {
      ReadSome(20);
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        running_ = false;
        ReadFor(std::chrono::milliseconds(100));
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
    }
    return -1;
  }
  /// Everything written to the terminal so far.
  const std::string& output() const { return output_; }
  /// The terminal's settings before the process started, and now.
  const termios& before() const { return before_; }
  termios now() const {
    termios t{};
    tcgetattr(slave_, &t);
    return t;
  }

 private:
  void ReadSome(int timeout_ms) {
    pollfd p{master_, POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return;
    char buffer[8192];
    for (ssize_t n; (n = read(master_, buffer, sizeof(buffer))) > 0;) output_.append(buffer, static_cast<size_t>(n));
  }

  int master_ = -1, slave_ = -1;
  pid_t pid_ = -1;
  bool running_ = true;
  termios before_{};
  std::string output_;
};

/// The lines of the frame that starts at the cursor-home at `home`, up to its
/// clear-to-end, without line clears and carriage returns.
std::vector<std::string> FrameAt(const std::string& out, size_t home) {
  const size_t end = out.find("\x1b[J", home);
  std::string frame = out.substr(home + 3, end == std::string::npos ? std::string::npos : end - home - 3);
  std::string clean;
  for (size_t i = 0; i < frame.size(); ++i) {
    if (frame.compare(i, 3, "\x1b[K") == 0) {
      i += 2;
    } else if (frame[i] != '\r') {
      clean += frame[i];
    }
  }
  std::vector<std::string> lines;
  std::istringstream in(clean);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

/// The lines of the last full frame written.
std::vector<std::string> LastFrame(const std::string& out) {
  const size_t home = out.rfind("\x1b[H");
  if (home == std::string::npos) return {};
  return FrameAt(out, home);
}

/// Every frame written, oldest first.
std::vector<std::vector<std::string>> AllFrames(const std::string& out) {
  std::vector<std::vector<std::string>> frames;
  for (size_t at = out.find("\x1b[H"); at != std::string::npos; at = out.find("\x1b[H", at + 3)) {
    frames.push_back(FrameAt(out, at));
  }
  return frames;
}

std::vector<std::string> Fields(const std::vector<std::string>& lines, const std::string& id) {
  for (const std::string& l : lines) {
    if (l.rfind(id + " ", 0) != 0) continue;
    std::istringstream in(l);
    std::vector<std::string> out;
    for (std::string f; in >> f;) out.push_back(f);
    return out;
  }
  return {};
}

int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

/// Checks that `top` exited 0 and left the terminal as it found it.
void CheckRestored(PtyProcess& top, int rc) {
  INFO(top.output());
  CHECK(rc == 0);
  const std::string& out = top.output();
  const size_t leave = out.rfind("\x1b[?25h\x1b[?1049l");
  REQUIRE(leave != std::string::npos);
  CHECK(leave > out.rfind("\x1b[H"));  // after the last frame
  const termios after = top.now();
  CHECK(after.c_lflag == top.before().c_lflag);
  CHECK(after.c_iflag == top.before().c_iflag);
  CHECK(after.c_oflag == top.before().c_oflag);
}

}  // namespace

TEST_CASE("sgad-top shows a live session in a pseudo-terminal and quits cleanly", "[netns]") {
  const std::string ckpt = WriteTinyCheckpoint("sgad_top");
  NetLab lab;
  const std::string ns = lab.AddHost("host");
  lab.Spawn("host", {kBinDir + "sgad-policy", "--checkpoint", ckpt, "--set", kSetUrlTtl0});
  lab.Spawn("host", {kBinDir + "sgad-sim", "--client", "sim0", "--set", kSetUrlTtl0, "--set", "episodes=100000",
                     "--set", "task_config.horizon=40", "--set", "seed=3"});
  lab.Spawn("host", {kBinDir + "sgad-sim", "--client", "sim1", "--set", kSetUrlTtl0, "--set", "clock=realtime",
                     "--set", "realtime_factor=2", "--set", "episodes=1000", "--set", "task_config.horizon=40"});
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const std::vector<std::string> top = {"ip", "netns", "exec", ns, kBinDir + "sgad-top", "--set", kSetUrlTtl0};

  {  // q after a few refreshes
    PtyProcess p(top, 160, 40);
    // Refresh until every row has what the checks below read (two heartbeats for a chunk
    // rate, an ended episode per simulator, sim1's clock announcement), or 60 s on a
    // loaded machine; at least 3.3 s so several frames are drawn.
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    p.ReadFor(std::chrono::milliseconds(3300));
    const auto ready = [](const std::vector<std::string>& f) {
      const std::vector<std::string> pol = Fields(f, "policy0"), s0 = Fields(f, "sim0"),
                                     s1 = Fields(f, "sim1");
      return pol.size() >= 13 && pol[1] == "ok" && pol[3] != "-" &&
             std::atof(pol[3].c_str()) > 0 && std::atof(pol[5].c_str()) > 0 && s0.size() >= 16 &&
             std::atoi(s0[2].c_str()) >= 1 &&
             s0[11] == "lockstep" && s0[14] != "-" && s0[6] != "-" && s1.size() >= 16 &&
             s1[11] == "realtime" && std::atoi(s1[2].c_str()) >= 1 && s1[14] != "-";
    };
    while (!ready(LastFrame(p.output())) && Clock::now() < deadline) {
      p.ReadFor(std::chrono::milliseconds(500));
    }
    // The rows are checked on this frame: on a loaded machine a later one, drawn before q
    // is read, may show the policy stale for a moment.
    const std::vector<std::string> frame = LastFrame(p.output());
    p.Send("q");
    const int rc = p.Wait(std::chrono::seconds(10));
    CheckRestored(p, rc);
    const std::string& out = p.output();
    CHECK(out.find("\x1b[?1049h") != std::string::npos);  // it used the alternate screen
    CHECK(Count(out, "\x1b[H") >= 3);                      // the first frame and refreshes
    INFO(out);
    // POLICY STATE CLI CHUNK/S P50MS P99MS QUEUE BATCH BATCH/S SAMPLER UP AUTH ERRORS
    const std::vector<std::string> policy = Fields(frame, "policy0");
    REQUIRE(policy.size() >= 13);
    CHECK(policy[1] == "ok");
    CHECK(policy[2] == "2");
    CHECK(std::stod(policy[3]) > 0);   // chunks per second
    CHECK(std::stod(policy[5]) > 0);   // p99 latency, ms
    // The sampler comes from the policy's config announcement, every tenth heartbeat.
    CHECK((policy[9] == "random" || policy[9] == "-"));
    CHECK(policy[11] == "off");
    // No errors. Heartbeats lost on a loaded machine (a gap in the status sequence) are
    // the only ones allowed: nothing is rejected.
    for (size_t i = 12; i < policy.size(); ++i) {
      INFO("errors field " << policy[i]);
      CHECK((policy[i] == "-" || policy[i].rfind("missed_heartbeats=", 0) == 0));
    }
    // SIM STATE EP STEP HELD LATE D DMAX RTT CHUNKS H CLOCK TASK SAMPLER LAST ...
    const std::vector<std::string> lockstep = Fields(frame, "sim0");
    REQUIRE(lockstep.size() >= 16);
    CHECK((lockstep[1] == "run" || lockstep[1] == "end"));
    CHECK(std::stoi(lockstep[2]) >= 1);  // 40-step episodes go by
    CHECK(lockstep[13] == "random");       // the sampler of the chunks it gets
    CHECK(std::stod(lockstep[14]) >= 0);  // the score of its last episode
    CHECK(lockstep[4] == "0");           // nothing held
    // Lockstep: each chunk answers the newest observation, in every frame drawn. A frame
    // drawn between an episode's first observation and its first chunk shows "-".
    int delay_frames = 0;
    for (const std::vector<std::string>& f : AllFrames(out)) {
      const std::vector<std::string> s0 = Fields(f, "sim0");
      if (s0.size() < 16 || s0[6] == "-") continue;
      CHECK(s0[6] == "0");
      ++delay_frames;
    }
    CHECK(delay_frames >= 1);
    CHECK(lockstep[10] == "8");
    CHECK(lockstep[11] == "lockstep");
    CHECK(lockstep[12] == "push_t");
    const std::vector<std::string> realtime = Fields(frame, "sim1");
    REQUIRE(realtime.size() >= 13);
    CHECK((realtime[1] == "run" || realtime[1] == "end"));
    CHECK(std::stoi(realtime[2]) >= 1);  // 2 s episodes (40 steps at 20 Hz) for about 5 s
    CHECK(std::stoi(realtime[3]) >= 0);
    CHECK(std::stoi(realtime[3]) <= 40);
    // The delay of its newest chunk, steps: a few at 20 Hz on an idle machine, more when
    // other jobs hold the cores, never past the 40-step episode.
    CHECK(std::stoi(realtime[6]) >= 0);
    CHECK(std::stoi(realtime[6]) <= 40);
    CHECK(realtime[11] == "realtime");   // from the config it announces as each episode starts
    REQUIRE(realtime.size() >= 16);      // ... LAST: the score of its last episode
    CHECK(std::stod(realtime[14]) >= 0);
  }
  // sgad-top installs its signal handlers before it enters the alternate screen, so a key
  // or signal sent after that sequence appears is handled; under load, starting it (and
  // `ip netns exec`) can take longer than any fixed wait.
  const auto wait_for_screen = [](PtyProcess& p) {
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (p.output().find("\x1b[?1049h") == std::string::npos && Clock::now() < deadline) {
      p.ReadFor(std::chrono::milliseconds(100));
    }
    REQUIRE(p.output().find("\x1b[?1049h") != std::string::npos);
    p.ReadFor(std::chrono::milliseconds(1200));  // a few frames
  };
  {  // Ctrl-C
    PtyProcess p(top, 100, 30);
    wait_for_screen(p);
    p.Send("\x03");
    CheckRestored(p, p.Wait(std::chrono::seconds(10)));
  }
  {  // SIGTERM
    PtyProcess p(top, 100, 30);
    wait_for_screen(p);
    p.Signal(SIGTERM);
    CheckRestored(p, p.Wait(std::chrono::seconds(10)));
  }
  {  // Not a terminal: one JSON line per process (the configs are heard by then).
    std::string out;
    CHECK(lab.Run("host", {kBinDir + "sgad-top", "--set", kSetUrlTtl0, "--once", "2.5", "--json"}, &out) == 0);
    INFO(out);
    int policies = 0, sims = 0;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("{", 0) != 0) continue;
      const Json j = ParseJsonLine(line, "sgad-top");
      if (j["kind"] == "policy") {
        ++policies;
        CHECK(j["id"] == "policy0");
        CHECK(j["clients"] == 2);
      } else {
        ++sims;
        CHECK(j["kind"] == "simulator");
        CHECK(j["step"].get<int>() >= 0);
        CHECK(j["clock"] == (j["id"] == "sim1" ? "realtime" : "lockstep"));
      }
    }
    CHECK(policies == 1);
    CHECK(sims == 2);
  }
  std::remove(ckpt.c_str());
}

}  // namespace sgad::testing
