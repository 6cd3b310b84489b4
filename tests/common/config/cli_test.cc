#include "common/config/cli.h"

#include <sstream>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

struct CliConfig {
  int rate = 10;
  std::string url;

  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("rate", rate, AtLeast(1));
    a.Field("url", url);
  }
};

/// Parses `args` (without the program name) with the config options attached.
ConfigOptions Parse(std::vector<std::string> args) {
  CLI::App app("test");
  ConfigOptions options;
  AddConfigOptions(app, &options);
  std::reverse(args.begin(), args.end());
  app.parse(args);
  return options;
}

}  // namespace

TEST_CASE("set overrides are collected in order and applied", "[config][cli]") {
  const ConfigOptions o = Parse({"--set", "rate=20", "--set", "url=memq://", "--set", "rate=30"});
  REQUIRE(o.overrides.size() == 3);
  const CliConfig c = LoadConfig<CliConfig>(o);
  CHECK(c.rate == 30);
  CHECK(c.url == "memq://");
}

TEST_CASE("print-config prints the effective config", "[config][cli]") {
  const ConfigOptions o = Parse({"--print-config", "--set", "rate=5"});
  CliConfig c;
  std::ostringstream out;
  CHECK(LoadConfigOrPrint(o, &c, out));
  CHECK(out.str().find("rate: 5") != std::string::npos);
}

TEST_CASE("the config option must name an existing file", "[config][cli]") {
  CHECK_THROWS_AS(Parse({"--config", "/nonexistent.yaml"}), CLI::ValidationError);
}

}  // namespace sgad
