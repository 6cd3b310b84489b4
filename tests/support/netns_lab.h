#pragma once

// Private network namespaces for multi-process tests over udpm (DESIGN §6).
//
// A NetLab creates hosts (network namespaces) whose only traffic stays inside them:
// a single host has `lo` up with a multicast route on it (udpm with ttl=0); hosts
// joined into a LAN get a veth pair each, plugged into a bridge that lives in its own
// "switch" namespace, with a multicast route on their LAN interface (udpm with ttl=1).
// Nothing is created in the caller's namespace. The destructor kills every process the
// lab started and deletes its namespaces, also when a test fails and unwinds; namespaces
// left by a lab whose process died (kill -9) are removed by the next lab.
// Needs root (CAP_SYS_ADMIN) and iproute2. Not thread-safe.

#include <sys/types.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace sgad {
namespace testing {

/// Where the build's executables are, with a trailing slash.
inline const std::string kBinDir = std::string(SGAD_BINARY_DIR) + "/bin/";
/// `--set` values for udpm on one host (ttl=0) and across a LAN (ttl=1).
inline constexpr const char* kSetUrlTtl0 = "lcm.url=udpm://239.255.76.67:7667?ttl=0";
inline constexpr const char* kSetUrlTtl1 = "lcm.url=udpm://239.255.76.67:7667?ttl=1";

/// A process started inside a namespace by NetLab::Spawn. Movable, not copyable; the lab
/// kills it at the latest when the lab is destroyed.
class LabProcess {
 public:
  LabProcess() = default;
  LabProcess(pid_t pid, std::string log_path) : pid_(pid), log_path_(std::move(log_path)) {}

  /// Waits up to `timeout` for the process to exit. Returns its exit code, 128+signal if
  /// it was killed, or -1 on timeout (the process keeps running).
  int Wait(std::chrono::milliseconds timeout);
  /// Sends `signal` to the process group.
  void Signal(int signal) const;
  /// True until Wait() has seen the process exit.
  bool running() const { return pid_ > 0 && !exited_; }
  /// Combined stdout and stderr of the process so far.
  std::string Output() const;
  /// Waits up to `timeout` for `text` to appear in Output(); true if it did.
  bool WaitForOutput(const std::string& text, std::chrono::milliseconds timeout) const;
  /// Process id.
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  std::string log_path_;
  bool exited_ = false;
  int exit_code_ = -1;
};

/// A set of private network namespaces for one test.
class NetLab {
 public:
  /// Returns true if namespaces can be created here; otherwise sets `why`.
  static bool Available(std::string* why);

  /// Sweeps namespaces left by dead labs. Throws std::runtime_error if not Available().
  NetLab();
  ~NetLab();
  NetLab(const NetLab&) = delete;
  NetLab& operator=(const NetLab&) = delete;

  /// Creates a host namespace with `lo` up and a multicast route on lo. Returns its
  /// namespace name. Throws std::runtime_error with the failing command.
  std::string AddHost(const std::string& host);
  /// Joins the given hosts into a LAN 10.77.<lan>.0/24 through a bridge in a switch
  /// namespace; each host's multicast route moves to its LAN interface `eth0`.
  void ConnectLan(const std::vector<std::string>& hosts);
  /// IPv4 address of a host on the LAN, e.g. "10.77.0.1"; empty if not on a LAN.
  std::string Address(const std::string& host) const;

  /// Starts `argv` inside `host`'s namespace with extra environment `env` ("K=V"), its
  /// output captured to a log file. Throws std::runtime_error if it cannot start.
  LabProcess& Spawn(const std::string& host, const std::vector<std::string>& argv,
                    const std::vector<std::string>& env = {});
  /// Runs a command inside `host` to completion; returns its exit code and appends its
  /// output to `output` if given.
  int Run(const std::string& host, const std::vector<std::string>& argv,
          std::string* output = nullptr, std::chrono::milliseconds timeout = std::chrono::seconds(60));

  /// Namespace names of this lab, for checking cleanup.
  std::vector<std::string> Namespaces() const;

  /// Every namespace currently present on the machine (from `ip netns list`).
  static std::vector<std::string> ListNamespaces();

 private:
  struct Host {
    std::string name;
    std::string netns;
    std::string address;
  };
  const Host& Find(const std::string& host) const;
  std::string NetnsName(const std::string& suffix) const;

  std::string prefix_;
  std::vector<Host> hosts_;
  std::vector<std::string> switches_;
  std::vector<std::unique_ptr<LabProcess>> processes_;
  std::string log_dir_;
  int lans_ = 0;
};

/// Runs argv (no shell) and returns its exit code; output appended to `output`. Throws
/// std::runtime_error if it cannot be started.
int RunCommand(const std::vector<std::string>& argv, std::string* output = nullptr);

}  // namespace testing
}  // namespace sgad
