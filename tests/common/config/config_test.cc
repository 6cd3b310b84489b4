#include "common/config/config.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

namespace sgad {
namespace {

struct InnerConfig {
  double beta = 40.0;
  int steps = 100;
  std::string scheduler = "ddpm";
  std::vector<double> drift = {0.0, 0.0};
  bool enabled = true;

  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("beta", beta, AtLeast(0.0));
    a.Field("steps", steps, InRange(1, 1000));
    a.Field("scheduler", scheduler, OneOf({"ddpm", "ddim", "edm", "flow"}));
    a.Field("drift", drift);
    a.Field("enabled", enabled);
  }
};

struct OuterConfig {
  std::string name = "default";
  int64_t seed = 7;
  InnerConfig policy;
  std::vector<InnerConfig> extra;

  template <typename Archive>
  void Visit(Archive& a) {
    a.Field("name", name);
    a.Field("seed", seed);
    a.Field("policy", policy);
    a.Field("extra", extra);
  }
};

/// Writes `text` to a temporary YAML file, removed on destruction.
class TempYaml {
 public:
  explicit TempYaml(const std::string& text) {
    path_ = "/tmp/sgad_config_test_" + std::to_string(getpid()) + "_" + std::to_string(counter_++) +
            ".yaml";
    std::ofstream(path_) << text;
  }
  ~TempYaml() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  std::string path_;
};

}  // namespace

TEST_CASE("defaults apply when the file is empty or absent", "[config]") {
  const OuterConfig c = LoadConfig<OuterConfig>("");
  CHECK(c.name == "default");
  CHECK(c.policy.beta == 40.0);
  TempYaml empty("");
  CHECK(LoadConfig<OuterConfig>(empty.path()).policy.steps == 100);
}

TEST_CASE("file values override defaults, keeping unspecified ones", "[config]") {
  TempYaml f("name: run\npolicy:\n  beta: 2.5\n  drift: [1.0, 1.5]\n");
  const OuterConfig c = LoadConfig<OuterConfig>(f.path());
  CHECK(c.name == "run");
  CHECK(c.policy.beta == 2.5);
  CHECK(c.policy.steps == 100);
  CHECK(c.policy.drift == std::vector<double>{1.0, 1.5});
}

TEST_CASE("an unknown key names its full path and the file", "[config]") {
  TempYaml f("policy:\n  betta: 3\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path()),
                    Catch::Contains(f.path()) && Catch::Contains("policy.betta") &&
                        Catch::Contains("unknown key") && Catch::Contains("beta"));
  TempYaml g("nmae: x\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(g.path()), Catch::Contains("'nmae'"));
}

TEST_CASE("unknown keys inside lists of structs are found", "[config]") {
  TempYaml f("extra:\n  - beta: 1\n  - bogus: 2\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path()), Catch::Contains("extra[1].bogus"));
}

TEST_CASE("a wrong type names the key and what was expected", "[config]") {
  TempYaml f("policy:\n  steps: many\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path()),
                    Catch::Contains("policy.steps") && Catch::Contains("expected an integer") &&
                        Catch::Contains("many"));
  TempYaml g("policy:\n  steps: 1.5\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(g.path()), Catch::Contains("policy.steps"));
  TempYaml h("policy: 3\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(h.path()),
                    Catch::Contains("'policy'") && Catch::Contains("mapping"));
  TempYaml i("policy:\n  drift: 1.0\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(i.path()),
                    Catch::Contains("policy.drift") && Catch::Contains("list"));
  TempYaml j("policy:\n  enabled: maybe\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(j.path()), Catch::Contains("policy.enabled"));
  TempYaml k("policy:\n  beta: .nan\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(k.path()), Catch::Contains("finite"));
}

TEST_CASE("out-of-range values and bad choices are rejected", "[config]") {
  TempYaml f("policy:\n  steps: 0\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path()),
                    Catch::Contains(f.path()) && Catch::Contains("policy.steps") &&
                        Catch::Contains("[1, 1000]"));
  TempYaml g("policy:\n  beta: -1\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(g.path()), Catch::Contains(">= 0.0"));
  TempYaml h("policy:\n  scheduler: dpm\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(h.path()),
                    Catch::Contains("'dpm' is not one of: ddpm, ddim, edm, flow"));
}

TEST_CASE("overrides apply after the file, in order", "[config]") {
  TempYaml f("policy:\n  beta: 2.5\n  steps: 10\n");
  const OuterConfig c = LoadConfig<OuterConfig>(
      f.path(), {"policy.beta=9", "policy.steps=20", "policy.steps=30", "name=x"});
  CHECK(c.policy.beta == 9.0);
  CHECK(c.policy.steps == 30);
  CHECK(c.name == "x");
  const OuterConfig d = LoadConfig<OuterConfig>("", {"policy.drift=[3, 4]"});
  CHECK(d.policy.drift == std::vector<double>{3.0, 4.0});
}

TEST_CASE("errors in overrides name the override, not the file", "[config]") {
  TempYaml f("policy:\n  beta: 2.5\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path(), {"policy.beta=abc"}),
                    Catch::Contains("--set policy.beta=abc") && Catch::Contains("policy.beta"));
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path(), {"policy.nope=1"}),
                    Catch::Contains("--set policy.nope=1") && Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path(), {"policy.beta"}),
                    Catch::Contains("expected key.path=value"));
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path(), {"policy.beta.x=1"}),
                    Catch::Contains("holds a value"));
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path(), {"policy..beta=1"}),
                    Catch::Contains("invalid key path"));
}

TEST_CASE("missing files and invalid YAML are reported with the file name", "[config]") {
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>("/nonexistent/x.yaml"),
                    Catch::Contains("/nonexistent/x.yaml") && Catch::Contains("cannot open"));
  TempYaml f("policy: [unclosed\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(f.path()),
                    Catch::Contains(f.path()) && Catch::Contains("invalid YAML"));
  TempYaml g("- a\n- b\n");
  CHECK_THROWS_WITH(LoadConfig<OuterConfig>(g.path()), Catch::Contains("mapping"));
}

TEST_CASE("the written YAML reads back to the same config", "[config]") {
  OuterConfig c;
  c.name = "yes";  // a string that YAML would read as a boolean
  c.seed = -3;
  c.policy.beta = 0.1;
  c.policy.drift = {1.5, -2.0};
  c.extra.resize(2);
  c.extra[1].scheduler = "edm";
  const std::string yaml = ConfigToYaml(c);
  const OuterConfig d = ParseConfig<OuterConfig>(yaml);
  CHECK(d.name == "yes");
  CHECK(d.seed == -3);
  CHECK(d.policy.beta == 0.1);
  CHECK(d.policy.drift == c.policy.drift);
  REQUIRE(d.extra.size() == 2);
  CHECK(d.extra[1].scheduler == "edm");
  CHECK(yaml.find("beta: 0.1\n") != std::string::npos);
  CHECK(ConfigToYaml(d) == yaml);
}

TEST_CASE("a choice of exactly two strings is two choices", "[config]") {
  // {"a", "b"} must not become std::string's iterator-pair constructor.
  const OneOf two({"lockstep", "realtime"});
  REQUIRE(two.choices.size() == 2);
  CHECK(two.choices[1] == "realtime");
}

TEST_CASE("overrides apply on top of a config in memory", "[config]") {
  OuterConfig c;
  c.policy.beta = 2.0;
  const OuterConfig d = WithOverrides(c, {"policy.steps=7", "name=x"});
  CHECK(d.policy.beta == 2.0);
  CHECK(d.policy.steps == 7);
  CHECK(d.name == "x");
  CHECK(c.policy.steps == 100);
  CHECK_THROWS_WITH(WithOverrides(c, {"policy.steps=0"}),
                    Catch::Contains("--set policy.steps=0") && Catch::Contains("[1, 1000]"));
}

TEST_CASE("ValidateConfig checks configs built in code", "[config]") {
  OuterConfig c;
  CHECK_NOTHROW(ValidateConfig(c));
  c.policy.steps = 5000;
  CHECK_THROWS_WITH(ValidateConfig(c), Catch::Contains("policy.steps"));
  c.policy.steps = 10;
  c.extra.resize(1);
  c.extra[0].scheduler = "bogus";
  CHECK_THROWS_WITH(ValidateConfig(c), Catch::Contains("extra[0].scheduler"));
}

}  // namespace sgad
