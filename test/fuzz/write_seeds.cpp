// Writes the binary seeds of the corpus (test/fuzz/corpus): a policy file of each
// distribution and the checkpoint_fuzz trainer's checkpoint, fresh and after one
// update. Run once by hand (write_seeds test/fuzz/corpus); the files are committed.
#include <cstdio>
#include <string>

#include "trpo_ros/core/atomic_file.h"
#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/core/trainer.h"

int main(int argc, char** argv) {
  using namespace trpo_ros;
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_seeds CORPUS_FOLDER\n");
    return 2;
  }
  const std::string corpus = argv[1];
  PolicyArchitecture a;
  a.distribution = "gaussian";
  a.observation_size = 3;
  a.action_size = 2;
  a.hidden_sizes = {4};
  TrainerSettings s;
  s.value_function.hidden_sizes = {4};
  Trainer trainer(a, s, 1);
  writeFileAtomically(corpus + "/checkpoint_fuzz/fresh.bin", trainer.checkpointBytes());
  ExperienceBatch batch;
  batch.paths.observations = Eigen::MatrixXd::Random(3, 8);
  batch.paths.actions = Eigen::MatrixXd::Random(2, 8);
  batch.paths.rewards = Eigen::VectorXd::Random(8);
  batch.paths.distributions = Eigen::MatrixXd::Zero(4, 8);
  batch.paths.segment_ends = {8};
  batch.paths.segment_terminal = {false};
  batch.paths.final_observations = Eigen::MatrixXd::Random(3, 1);
  batch.paths.simulator_steps = 8;
  trainer.update({batch});
  writeFileAtomically(corpus + "/checkpoint_fuzz/updated.bin", trainer.checkpointBytes());

  PolicyFileContents gaussian = policyFileContents(trainer.policy());
  gaussian.task = "fuzz";
  gaussian.joint_names = {"a", "b"};
  gaussian.action_low = Eigen::VectorXd::Constant(2, -1.0);
  gaussian.action_high = Eigen::VectorXd::Constant(2, 1.0);
  gaussian.policy_version = 1;
  savePolicyFile(corpus + "/policy_file_fuzz/gaussian.trpo", gaussian);
  PolicyArchitecture c;
  c.distribution = "categorical";
  c.observation_size = 2;
  c.action_size = 3;
  PolicyFileContents categorical = policyFileContents(StochasticPolicy(c, 2));
  categorical.task = "fuzz";
  categorical.joint_names = {"x"};
  savePolicyFile(corpus + "/policy_file_fuzz/categorical.trpo", categorical);
  return 0;
}
