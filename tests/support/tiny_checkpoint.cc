#include "tests/support/tiny_checkpoint.h"

#include <unistd.h>

#include "model/checkpoint.h"
#include "training/learner.h"

namespace sgad {
namespace testing {

std::string WriteTinyCheckpoint(const std::string& stem) {
  Checkpoint ck;
  PolicyConfig& p = ck.config.policy;
  p.obs_dim = 20;
  p.action_dim = 2;
  p.network.hidden_dim = 32;
  p.network.num_blocks = 1;
  p.network.time_embed_dim = 8;
  p.scheduler.type = "ddim";
  p.scheduler.diffusion.ddim_steps = 10;
  ck.obs_normalizer = Normalizer(Eigen::VectorXd::Zero(20), Eigen::VectorXd::Constant(20, 512));
  ck.action_normalizer = Normalizer(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Constant(2, 512));
  ck.params = MakeDenoiser<float>(p.network, ShapeOf(p), 1)->params();
  ck.ema = ck.params;
  const std::string path = "/tmp/" + stem + "_" + std::to_string(getpid()) + ".h5";
  SaveCheckpoint(path, ck);
  return path;
}

}  // namespace testing
}  // namespace sgad
