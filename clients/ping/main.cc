// sgad-ping: checks that LCM messages flow between processes or hosts.
//   sgad-ping echo  [--id NAME] [--count N] [--duration S]   answer probes
//   sgad-ping probe [--count N] [--rate HZ] [--size B] [--responder NAME] [--json]

#include <unistd.h>

#include <csignal>
#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "common/config/cli.h"
#include "common/transport/link_probe.h"

namespace {

/// The configuration of sgad-ping: only the LCM connection.
struct PingConfig {
  sgad::LcmConfig lcm;  ///< the LCM connection

  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("lcm", lcm);
  }
};

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) { g_stop = 1; }

std::string DefaultId(const char* role) {
  char host[64] = {0};
  gethostname(host, sizeof(host) - 1);
  return fmt::format("{}-{}-{}", role, host, getpid());
}

}  // namespace

int main(int argc, char** argv) {
  sgad::Tool tool("sgad-ping", "sgad-ping: checks that LCM messages flow between processes or hosts", 2);
  CLI::App& app = tool.app();
  const sgad::ConfigOptions& config_options = tool.options();
  app.require_subcommand(0, 1);

  std::string echo_id;
  int64_t echo_count = 0;
  double echo_duration_s = 0;
  CLI::App* echo = app.add_subcommand("echo", "answer probes until stopped");
  echo->add_option("--id", echo_id, "responder id (default: echo-<host>-<pid>)");
  echo->add_option("--count", echo_count, "exit after answering this many probes (0: never)");
  echo->add_option("--duration", echo_duration_s, "exit after this many seconds (0: never)");

  sgad::ProbeOptions probe_options;
  double connect_timeout_s = 5.0;
  bool json = false;
  CLI::App* probe = app.add_subcommand("probe", "send probes and report loss and round-trip time");
  probe->add_option("--id", probe_options.sender_id, "sender id (default: probe-<host>-<pid>)");
  probe->add_option("--responder", probe_options.responder_id,
                    "count only echoes from this responder id");
  probe->add_option("--count", probe_options.count, "probes to send")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  probe->add_option("--rate", probe_options.rate_hz, "probes per second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  probe->add_option("--size", probe_options.payload_bytes, "payload bytes per probe")
      ->check(CLI::Range(0, 65000))
      ->capture_default_str();
  probe->add_option("--connect-timeout", connect_timeout_s, "seconds to wait for a responder")
      ->capture_default_str();
  probe->add_flag("--json", json, "print the report as one line of JSON");

  return tool.Run(argc, argv, [&] {
    PingConfig config;
    if (sgad::LoadConfigOrPrint(config_options, &config)) return 0;
    if (!echo->parsed() && !probe->parsed()) {
      std::cerr << "sgad-ping: choose 'echo' or 'probe'\n" << app.help();
      return 2;
    }
    sgad::Transport transport(config.lcm);
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);

    if (echo->parsed()) {
      sgad::PingEcho responder(transport, echo_id.empty() ? DefaultId("echo") : echo_id);
      std::cerr << fmt::format("sgad-ping: echoing on {} at {}\n", sgad::kPingChannel,
                               transport.url());
      const auto start = std::chrono::steady_clock::now();
      while (!g_stop) {
        transport.Handle(std::chrono::milliseconds(100));
        if (echo_count > 0 && responder.echoed() >= echo_count) break;
        if (echo_duration_s > 0 &&
            std::chrono::steady_clock::now() - start >
                std::chrono::duration<double>(echo_duration_s)) {
          break;
        }
      }
      std::cerr << fmt::format("sgad-ping: answered {} probes\n", responder.echoed());
      return 0;
    }

    if (probe_options.sender_id.empty()) probe_options.sender_id = DefaultId("probe");
    probe_options.connect_timeout =
        std::chrono::milliseconds(static_cast<int64_t>(connect_timeout_s * 1000));
    const sgad::ProbeReport report = sgad::RunProbe(transport, probe_options);
    if (json) {
      std::cout << report.ToJson() << "\n";
    } else if (!report.connected) {
      std::cout << fmt::format("no responder answered within {} s at {}\n", connect_timeout_s,
                               transport.url());
    } else {
      std::cout << fmt::format(
          "{} probes of {} bytes at {}: {} received, {} lost, {} duplicates, {} out of order; "
          "rtt p50 {} us, p99 {} us, max {} us\n",
          report.sent, probe_options.payload_bytes, transport.url(), report.received, report.lost,
          report.duplicates, report.out_of_order, report.rtt_p50_us, report.rtt_p99_us,
          report.rtt_max_us);
    }
    return report.connected && report.lost == 0 ? 0 : 1;
  });
}
