// Every registered sampler constructs and decides; names and settings come from the registry.

#include "service/samplers/registry.h"

#include <set>

#include <catch2/catch.hpp>

#include "service/samplers/sampler_settings.h"
#include "tests/support/test_policies.h"

namespace sgad {
namespace {

constexpr int kA = 2, kH = 16, kTo = 2, kO = 3;

Policy MakePolicy(uint64_t seed) { return testing::SmallUntrainedPolicy("ddim", seed); }

Eigen::MatrixXd Obs(double v) { return testing::SmallObsHistory(v); }

}  // namespace

TEST_CASE("every registered sampler constructs and decides with and without a prior",
          "[samplers][registry]") {
  const Policy strong = MakePolicy(3), weak = MakePolicy(4);
  REQUIRE(SamplerRegistry().size() == SamplerNames().size());
  std::set<std::string> names;
  for (const SamplerInfo& info : SamplerRegistry()) {
    INFO(info.name);
    CHECK(names.insert(info.name).second);  // unique
    CHECK_FALSE(info.summary.empty());
    CHECK_FALSE(info.bench_samples.empty());
    const int n = info.traits.single_sample ? 1 : 3;
    const Sampler sampler(SamplerConfig(info.name, n), strong,
                          info.traits.needs_weak ? &weak : nullptr);
    CHECK(sampler.traits().guides == info.traits.guides);
    // Two clients in one batch: one without a prior, one mid-episode.
    ClientState fresh, mid;
    const SamplerResult seed_chunk =
        sampler.Decide({SamplerRequest{Obs(0.2), nullptr, 1}}).at(0);
    mid.Accept(seed_chunk.chunk, 4);
    const std::vector<SamplerResult> out =
        sampler.Decide({SamplerRequest{Obs(0.3), &fresh, 7}, SamplerRequest{Obs(0.4), &mid, 8}});
    REQUIRE(out.size() == 2);
    for (const SamplerResult& r : out) {
      CHECK(r.chunk.rows() == kA);
      CHECK(r.chunk.cols() == kH);
      CHECK(r.chunk.allFinite());
      CHECK(r.num_candidates == n);
      CHECK(r.chosen >= 0);
      CHECK(r.chosen < n);
    }
    CHECK(out[0].prior_distances.empty());
    CHECK(out[1].prior_distances.size() == static_cast<size_t>(n));
    // Deterministic: the same requests give the same bits.
    const std::vector<SamplerResult> again =
        sampler.Decide({SamplerRequest{Obs(0.3), &fresh, 7}, SamplerRequest{Obs(0.4), &mid, 8}});
    CHECK(again[0].chunk == out[0].chunk);
    CHECK(again[1].chunk == out[1].chunk);
    // A sampler that needs a weak policy says so when it has none.
    if (info.traits.needs_weak) {
      CHECK_THROWS_WITH(Sampler(SamplerConfig(info.name, n), strong), Catch::Contains("weak policy"));
    }
    if (info.traits.single_sample) {
      CHECK_THROWS_WITH(Sampler(SamplerConfig(info.name, 2), strong, &weak),
                        Catch::Contains("num_samples must be 1"));
    }
  }
}

TEST_CASE("an unknown sampler name is refused with the valid names", "[samplers][registry]") {
  std::string valid;
  for (const std::string& name : SamplerNames()) valid += (valid.empty() ? "" : ", ") + name;
  CHECK_THROWS_WITH(FindSampler("nosuch"), Catch::Contains("unknown sampler 'nosuch'") &&
                                               Catch::Contains(valid));
  const Policy p = MakePolicy(3);
  CHECK_THROWS_WITH(Sampler(SamplerConfig("nosuch"), p), Catch::Contains(valid));
  // In a config: the key, and every valid name.
  try {
    ParseConfig<SamplerConfig>("name: nosuch\n");
    FAIL("no error");
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    CHECK(what.find("name") != std::string::npos);
    for (const std::string& name : SamplerNames()) CHECK(what.find(name) != std::string::npos);
  }
}

TEST_CASE("sampler settings are flat keys: the named sampler's are kept", "[samplers][registry]") {
  const SamplerConfig c = ParseConfig<SamplerConfig>("name: selfgad\nbeta: 12\nnum_samples: 4\n");
  CHECK(c.num_samples == 4);
  CHECK(c.settings<SelfGadSettings>().beta == 12.0);
  CHECK(c.Report().beta == 12.0);
  // --set style overrides, including a name switched on top of another sampler's keys.
  const SamplerConfig d =
      WithOverrides(ParseConfig<SamplerConfig>("name: ema\nema_lambda: 0.25\n"),
                    {"name=selfgad", "beta=40", "guidance_decay=0.25"});
  CHECK(d.name == "selfgad");
  CHECK(d.Report().beta == 40.0);
  CHECK(d.Report().decay == 0.25);
  // A key of no sampler is an error; a key of another sampler is range-checked.
  CHECK_THROWS_WITH(ParseConfig<SamplerConfig>("name: random\nbetta: 1\n"),
                    Catch::Contains("unknown key") && Catch::Contains("beta"));
  CHECK_THROWS_AS(ParseConfig<SamplerConfig>("name: random\nema_lambda: 2\n"), ConfigError);
  // Only the named sampler's settings are printed.
  const std::string yaml = ConfigToYaml(SamplerConfig("coherence", 4));
  CHECK(yaml.find("coherence_decay") != std::string::npos);
  CHECK(yaml.find("beta") == std::string::npos);
  // Copies are deep.
  SamplerConfig e = c;
  e.settings<SelfGadSettings>().beta = 1.0;
  CHECK(c.settings<SelfGadSettings>().beta == 12.0);
  // Asking for the wrong settings type is an error naming the sampler.
  CHECK_THROWS_WITH(c.settings<GuidanceSettings>(), Catch::Contains("selfgad"));
  CHECK_FALSE(SamplerHelp().empty());
}

TEST_CASE("selfgad defaults to the reference code's operator, selfgad_proximal to ours",
          "[samplers][registry]") {
  const SelfGadSettings paper = SamplerConfig("selfgad").settings<SelfGadSettings>();
  CHECK(paper.beta == 4000.0);
  CHECK(paper.beta_scale == "reference");
  CHECK(paper.reference_batch == 101);
  CHECK_FALSE(paper.squared_norm);
  CHECK(paper.guidance_form == "reference");
  CHECK(paper.guidance_overlap == "reference");
  CHECK(paper.guidance_init == "prior");
  const SelfGadSettings ours = SamplerConfig("selfgad_proximal").settings<SelfGadSettings>();
  CHECK(ours.beta == 40.0);
  CHECK(ours.beta_scale == "per_sample");
  CHECK(ours.squared_norm);
  CHECK(ours.guidance_form == "proximal");
  CHECK(ours.guidance_overlap == "aligned");
  CHECK(ours.guidance_init == "noise");
  // Every switch is a key, checked on load.
  const SamplerConfig c = ParseConfig<SamplerConfig>(
      "name: selfgad_proximal\nguidance_overlap: reference\nguidance_init: prior\nbeta_scale: reference\n");
  CHECK(c.settings<SelfGadSettings>().guidance_overlap == "reference");
  CHECK(c.settings<SelfGadSettings>().guidance_init == "prior");
  CHECK(c.settings<SelfGadSettings>().squared_norm);  // the rest keeps selfgad_proximal's defaults
  CHECK_THROWS_WITH(ParseConfig<SamplerConfig>("name: selfgad\nguidance_init: zeros\n"),
                    Catch::Contains("guidance_init"));
  CHECK_THROWS_WITH(ParseConfig<SamplerConfig>("name: selfgad\nreference_batch: 0\n"),
                    Catch::Contains("reference_batch"));
  // The adaptive beta rules and their parameters: documented defaults, bounds checked.
  CHECK(paper.beta_rule == "fixed");
  CHECK(paper.motion_gain == 1.2);
  CHECK(paper.motion_step == 0.05);
  CHECK(paper.motion_smoothing == 0.1);
  const SamplerConfig m = ParseConfig<SamplerConfig>(
      "name: selfgad\nbeta_rule: motion\nmotion_gain: 1.3\nmotion_step: 0.1\n");
  CHECK(m.settings<SelfGadSettings>().beta_rule == "motion");
  CHECK(m.settings<SelfGadSettings>().motion_gain == 1.3);
  CHECK(m.settings<SelfGadSettings>().motion_step == 0.1);
  CHECK_THROWS_WITH(ParseConfig<SamplerConfig>("name: selfgad\nbeta_rule: drift\n"),
                    Catch::Contains("beta_rule") && Catch::Contains("motion_mean"));
  CHECK_THROWS_WITH(ParseConfig<SamplerConfig>("name: selfgad\nmotion_gain: -1\n"),
                    Catch::Contains("motion_gain"));
  CHECK_THROWS_WITH(ParseConfig<SamplerConfig>("name: selfgad\nmotion_step: -0.1\n"),
                    Catch::Contains("motion_step"));
  CHECK_THROWS_WITH(ParseConfig<SamplerConfig>("name: selfgad\nmotion_smoothing: 0\n"),
                    Catch::Contains("motion_smoothing"));
  CHECK_THROWS_WITH(ParseConfig<SamplerConfig>("name: selfgad\nmotion_smoothing: 1.5\n"),
                    Catch::Contains("motion_smoothing"));
}

}  // namespace sgad
