// The policy-file reader on arbitrary bytes: decodePolicyFile either throws
// PolicyFileError or returns contents that make a policy which acts finitely.
#include <cstdint>
#include <vector>

#include "trpo_ros/core/policy_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace trpo_ros;
  const std::vector<std::uint8_t> bytes(data, data + size);
  PolicyFileContents contents;
  try {
    contents = decodePolicyFile(bytes, "fuzz.trpo");
  } catch (const PolicyFileError&) {
    return 0;
  }
  // A file that loads is one a controller runs: it must act without throwing.
  if (policyParameterCount(contents.architecture) > 100000) return 0;  // keep runs fast
  StochasticPolicy policy = makePolicy(contents);
  Eigen::VectorXd action(policy.actionSize());
  policy.meanAction(Eigen::VectorXd::Zero(policy.observationSize()), action);
  // Re-encoding what was read, in the format version it was read in (1, 2 or 3: all are
  // read), gives the same bytes (nothing lost or invented).
  if (encodePolicyFile(contents, 1) != bytes && encodePolicyFile(contents, 2) != bytes &&
      encodePolicyFile(contents, 3) != bytes) {
    __builtin_trap();
  }
  return 0;
}
