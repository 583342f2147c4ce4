// The trainer-checkpoint reader on arbitrary bytes: loadCheckpointBytes either throws
// CheckpointError leaving the trainer bit-identical, or restores a state that saves
// and restores again unchanged.
#include <cstdint>
#include <vector>

#include "trpo_ros/core/policy_file.h"
#include "trpo_ros/core/trainer.h"

namespace {

trpo_ros::Trainer makeTrainer() {
  // The architecture of the corpus's checkpoints (test/fuzz/corpus/checkpoint_fuzz).
  trpo_ros::PolicyArchitecture a;
  a.distribution = "gaussian";
  a.observation_size = 3;
  a.action_size = 2;
  a.hidden_sizes = {4};
  trpo_ros::TrainerSettings s;
  s.value_function.hidden_sizes = {4};
  return trpo_ros::Trainer(a, s, 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trpo_ros;
  static const Trainer fresh = makeTrainer();
  static const std::vector<std::uint8_t> fresh_bytes = fresh.checkpointBytes();
  Trainer trainer = fresh;
  const std::vector<std::uint8_t> bytes(data, data + size);
  try {
    trainer.loadCheckpointBytes(bytes, "fuzz.bin");
  } catch (const CheckpointError&) {
    if (trainer.checkpointBytes() != fresh_bytes) __builtin_trap();  // changed on error
    return 0;
  }
  // What was restored is kept exactly: saved and restored again, it is the same state.
  const std::vector<std::uint8_t> saved = trainer.checkpointBytes();
  Trainer again = fresh;
  again.loadCheckpointBytes(saved, "saved");
  if (again.checkpointBytes() != saved) __builtin_trap();
  return 0;
}
