#include "tests/support/netns_lab.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace sgad {
namespace testing {
namespace {

constexpr const char* kPrefix = "sgadlab-";

std::vector<char*> CArgv(const std::vector<std::string>& argv) {
  std::vector<char*> out;
  for (const std::string& a : argv) out.push_back(const_cast<char*>(a.c_str()));
  out.push_back(nullptr);
  return out;
}

/// Waits for `pid`, up to `timeout`; returns the exit status as in LabProcess::Wait.
int WaitPid(pid_t pid, std::chrono::milliseconds timeout, bool* exited) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      *exited = true;
      if (WIFEXITED(status)) return WEXITSTATUS(status);
      if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
      return -1;
    }
    if (r < 0) {
      *exited = true;
      return -1;
    }
    if (std::chrono::steady_clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void Check(const std::vector<std::string>& argv) {
  std::string output;
  const int rc = RunCommand(argv, &output);
  if (rc != 0) {
    throw std::runtime_error(
        fmt::format("'{}' failed with exit code {}: {}", fmt::join(argv, " "), rc, output));
  }
}

/// Kills every process inside a namespace, then deletes it. Never throws.
void DeleteNamespace(const std::string& ns) {
  std::string pids;
  if (RunCommand({"ip", "netns", "pids", ns}, &pids) == 0) {
    std::istringstream in(pids);
    for (pid_t pid; in >> pid;) kill(pid, SIGKILL);
  }
  for (int attempt = 0; attempt < 50; ++attempt) {
    if (RunCommand({"ip", "netns", "del", ns}) == 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

int RunCommand(const std::vector<std::string>& argv, std::string* output) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    std::vector<char*> args = CArgv(argv);
    execvp(args[0], args.data());
    _exit(127);
  }
  close(fds[1]);
  std::string text;
  char buffer[4096];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof(buffer))) != 0;) {
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    text.append(buffer, static_cast<size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (output) *output += text;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

int LabProcess::Wait(std::chrono::milliseconds timeout) {
  if (pid_ <= 0) return -1;
  if (exited_) return exit_code_;
  const int code = WaitPid(pid_, timeout, &exited_);
  if (exited_) exit_code_ = code;
  return code;
}

void LabProcess::Signal(int signal) const {
  if (pid_ > 0 && !exited_) kill(-pid_, signal);
}

bool LabProcess::WaitForOutput(const std::string& text, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (Output().find(text) == std::string::npos) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

std::string LabProcess::Output() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool NetLab::Available(std::string* why) {
  if (geteuid() != 0) {
    *why = "network namespaces need root (CI runs as root); run with sudo or skip label netns";
    return false;
  }
  std::string out;
  if (RunCommand({"ip", "-V"}, &out) != 0) {
    *why = "iproute2 ('ip') is not installed: " + out;
    return false;
  }
  return true;
}

NetLab::NetLab() {
  std::string why;
  if (!Available(&why)) throw std::runtime_error(why);
  static int counter = 0;
  prefix_ = fmt::format("{}{}-{}-", kPrefix, getpid(), counter++);
  // Sweep namespaces of labs whose process no longer exists.
  for (const std::string& ns : ListNamespaces()) {
    if (ns.rfind(kPrefix, 0) != 0) continue;
    const pid_t owner = static_cast<pid_t>(std::atoi(ns.c_str() + std::strlen(kPrefix)));
    if (owner > 0 && kill(owner, 0) != 0 && errno == ESRCH) DeleteNamespace(ns);
  }
  char dir_template[] = "/tmp/sgad-netlab-XXXXXX";
  if (!mkdtemp(dir_template)) throw std::runtime_error("mkdtemp failed");
  log_dir_ = dir_template;
}

NetLab::~NetLab() {
  for (auto& p : processes_) {
    if (p->running()) {
      p->Signal(SIGKILL);
      p->Wait(std::chrono::seconds(5));
    }
  }
  for (const Host& h : hosts_) DeleteNamespace(h.netns);
  for (const std::string& s : switches_) DeleteNamespace(s);
  RunCommand({"rm", "-rf", log_dir_});
}

std::string NetLab::NetnsName(const std::string& suffix) const { return prefix_ + suffix; }

std::string NetLab::AddHost(const std::string& host) {
  for (const Host& h : hosts_) {
    if (h.name == host) throw std::invalid_argument("host '" + host + "' exists already");
  }
  Host h{host, NetnsName(host), ""};
  Check({"ip", "netns", "add", h.netns});
  hosts_.push_back(h);
  Check({"ip", "-n", h.netns, "link", "set", "lo", "up"});
  Check({"ip", "-n", h.netns, "route", "add", "224.0.0.0/4", "dev", "lo"});
  return h.netns;
}

void NetLab::ConnectLan(const std::vector<std::string>& hosts) {
  const int lan = lans_++;
  const std::string sw = NetnsName(fmt::format("switch{}", lan));
  Check({"ip", "netns", "add", sw});
  switches_.push_back(sw);
  Check({"ip", "-n", sw, "link", "add", "br0", "type", "bridge", "mcast_snooping", "0"});
  Check({"ip", "-n", sw, "link", "set", "br0", "up"});
  for (size_t i = 0; i < hosts.size(); ++i) {
    Host* h = nullptr;
    for (Host& candidate : hosts_) {
      if (candidate.name == hosts[i]) h = &candidate;
    }
    if (!h) throw std::invalid_argument("unknown host '" + hosts[i] + "'");
    const std::string port = fmt::format("port{}", i);
    h->address = fmt::format("10.77.{}.{}", lan, i + 1);
    Check({"ip", "-n", sw, "link", "add", port, "type", "veth", "peer", "name", "eth0", "netns",
           h->netns});
    Check({"ip", "-n", sw, "link", "set", port, "master", "br0"});
    Check({"ip", "-n", sw, "link", "set", port, "up"});
    Check({"ip", "-n", h->netns, "addr", "add", h->address + "/24", "dev", "eth0"});
    Check({"ip", "-n", h->netns, "link", "set", "eth0", "up"});
    Check({"ip", "-n", h->netns, "route", "del", "224.0.0.0/4", "dev", "lo"});
    Check({"ip", "-n", h->netns, "route", "add", "224.0.0.0/4", "dev", "eth0"});
  }
}

std::string NetLab::Address(const std::string& host) const { return Find(host).address; }

const NetLab::Host& NetLab::Find(const std::string& host) const {
  for (const Host& h : hosts_) {
    if (h.name == host) return h;
  }
  throw std::invalid_argument("unknown host '" + host + "'");
}

LabProcess& NetLab::Spawn(const std::string& host, const std::vector<std::string>& argv,
                          const std::vector<std::string>& env) {
  const Host& h = Find(host);
  const std::string log =
      fmt::format("{}/{}-{}.log", log_dir_, processes_.size(), host);
  std::vector<std::string> full = {"ip", "netns", "exec", h.netns};
  full.insert(full.end(), argv.begin(), argv.end());
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    setpgid(0, 0);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
    }
    for (const std::string& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> args = CArgv(full);
    execvp(args[0], args.data());
    _exit(127);
  }
  setpgid(pid, pid);
  processes_.push_back(std::make_unique<LabProcess>(pid, log));
  return *processes_.back();
}

int NetLab::Run(const std::string& host, const std::vector<std::string>& argv,
                std::string* output, std::chrono::milliseconds timeout) {
  LabProcess& p = Spawn(host, argv);
  int code = p.Wait(timeout);
  if (p.running()) {
    p.Signal(SIGKILL);
    p.Wait(std::chrono::seconds(5));
    code = -1;
  }
  if (output) *output += p.Output();
  return code;
}

std::vector<std::string> NetLab::Namespaces() const {
  std::vector<std::string> out;
  for (const Host& h : hosts_) out.push_back(h.netns);
  out.insert(out.end(), switches_.begin(), switches_.end());
  return out;
}

std::vector<std::string> NetLab::ListNamespaces() {
  std::string out;
  RunCommand({"ip", "netns", "list"}, &out);
  std::vector<std::string> names;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    const size_t space = line.find(' ');
    if (!line.empty()) names.push_back(line.substr(0, space));
  }
  return names;
}

}  // namespace testing
}  // namespace sgad
