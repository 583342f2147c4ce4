#pragma once
/// @file trpo.h
/// One policy update of Trust Region Policy Optimization (paper sections 4-6, appendix C):
///   maximise L_theta_old(theta) subject to mean_s KL(pi_old(.|s) || pi_theta(.|s)) <= delta.
/// g = dL/dtheta at theta_old; s ~= A^-1 g by conjugate gradient on Fisher-vector
/// products (fisher.h); beta = sqrt(2 delta / s^T A s); then a backtracking line search on
/// theta_old + beta 0.8^j s until the KL bound holds and L improves.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "trpo_ros/core/fisher.h"
#include "trpo_ros/core/policy.h"
#include "trpo_ros/core/surrogate.h"

namespace trpo_ros {

/// How the step is chosen; the paper's section 8 compares these.
enum class StepRule {
  /// TRPO. s = CG(A, g), A the analytic Fisher (Hessian of the mean KL) on the
  /// subsample plus damping; step beta s, beta = sqrt(2 max_kl / s^T A s); backtrack by
  /// backtrack_ratio until the MEAN KL over the batch <= max_kl and L improves.
  kTrpo,
  /// Natural policy gradient with a fixed step (eq. 17 and below it):
  /// theta_new = theta_old + natural_step_size * s, s = CG(A, g) as for kTrpo. No KL bound
  /// and no line search; accepted whenever the step is finite.
  kNaturalGradientFixedStep,
  /// As kTrpo, but A is the empirical FIM, the mean of grad log pi grad log pi^T over the
  /// subsample's sampled actions (FisherKind::kEmpirical, section 6), plus damping.
  kEmpiricalFisher,
  /// As kTrpo, but the line search bounds the MAXIMUM over the batch's states of the KL
  /// (eq. 11) by max_kl instead of the mean (the step size beta is still from s^T A s).
  kMaxKl,
};

/// Most threads one Fisher-vector product may start (a sanity bound on a setting).
constexpr int kMaxFvpThreads = 64;

struct TrpoSettings {
  using StepRule = ::trpo_ros::StepRule;
  StepRule step_rule = StepRule::kTrpo;
  double max_kl = 0.01;            ///< delta, nats (paper: 0.01)
  int cg_iterations = 10;          ///< k, products with A (paper: 10)
  double cg_residual_tol = 1e-10;  ///< CG stops once |g - A s|^2 is below this
  double damping = 0.1;            ///< A + damping I (references: 0.1)
  double fvp_subsample = 0.1;      ///< fraction of states in the Fisher product (paper: 10%)
  std::uint64_t fvp_seed = 0;      ///< picks that subsample (vary it per iteration)
  /// Fisher-vector products in float (FisherVectorProductF): about half the time, at
  /// ~1e-6 relative error in A v; CG, the step and the line search stay double.
  bool fvp_single_precision = true;
  /// Threads the Fisher-vector products run on: the states split into this many fixed
  /// blocks (FisherSettings::blocks), so results depend on it but not on timing. The
  /// line search's forward passes run on as many threads, in column blocks
  /// (column_blocks.h): there every state's result is bit for bit that of one thread.
  int fvp_threads = 1;
  double backtrack_ratio = 0.8;    ///< step fraction shrink per line-search step
  int max_backtracks = 10;         ///< candidate steps tried: fractions ratio^j, j < this
  double natural_step_size = 0.1;  ///< 1/lambda of kNaturalGradientFixedStep (unused otherwise)
};

/// The first setting out of its range, named as in the config with its value
/// ("fvp_threads must be in [1, 64], got 0"); empty when every setting is valid.
std::string trpoSettingsProblem(const TrpoSettings& settings);

/// What an update did. KL and surrogate values are of the theta returned.
struct TrpoStats {
  bool accepted = false;              ///< theta changed
  std::string message;                ///< "accepted", or why theta was left unchanged
  double surrogate_before = 0.0;      ///< L(theta_old)
  double surrogate_after = 0.0;       ///< L(returned theta)
  double expected_improvement = 0.0;  ///< g^T (theta_new - theta_old); 0 when rejected
  double actual_improvement = 0.0;    ///< surrogate_after - surrogate_before
  double mean_kl = 0.0;               ///< mean over the batch's states of KL(old || returned)
  double max_kl = 0.0;                ///< max over states of the same
  double entropy = 0.0;               ///< mean entropy of pi_old over the batch's states, nats
  double gradient_norm = 0.0;         ///< |g|
  int cg_iterations = 0;
  double cg_residual = 0.0;    ///< |g - A s|
  double shs = 0.0;            ///< s^T A s
  double step_size = 0.0;      ///< beta (or natural_step_size) multiplying s
  double step_fraction = 0.0;  ///< fraction of beta s taken (backtrack_ratio^j); 0 if rejected
  int line_search_steps = 0;   ///< candidate steps evaluated
  int fvp_states = 0;          ///< states in the Fisher-vector product
};

/// Memory of trpoUpdate kept from one call to the next: the batch's forward pass (for
/// the gradient and the line search) and the Fisher-vector product's. With the same
/// batch size, a later update reuses it instead of allocating (and first touching) some
/// 100 bytes per sample and hidden unit again. One workspace per thread.
struct TrpoWorkspace {
  PolicyWorkspace batch;
  Eigen::MatrixXd params;           ///< D x S
  Eigen::MatrixXd params_gradient;  ///< D x S
  PolicyWorkspace fvp;              ///< FVP forward pass (double precision)
  PolicyWorkspaceF fvp_single;      ///< FVP forward pass (single precision)
  /// The FVP's forward passes of its blocks 1.. (fvp_threads > 1).
  std::vector<PolicyWorkspace> fvp_blocks;
  std::vector<PolicyWorkspaceF> fvp_single_blocks;
  /// Threads of the update (fvp_threads > 1; the FVP's blocks, the line search's, the
  /// Trainer's advantages), kept for the next update: starting threads per update took
  /// tens of ms on a loaded machine (`./trpo bench update`'s advantage_ms).
  std::unique_ptr<BlockThreads> threads;
  /// `threads` with `blocks` blocks (started, or restarted for another count); nullptr
  /// for one block.
  BlockThreads* threadsFor(int blocks) {
    if (blocks <= 1) return nullptr;
    if (!threads || threads->blocks() != blocks) threads = std::make_unique<BlockThreads>(blocks);
    return threads.get();
  }
  /// The line search's forward passes, one per column block (fvp_threads > 1).
  struct BlockForward {
    PolicyWorkspace forward;
    Eigen::MatrixXd params;  ///< D x the block's states
  };
  std::vector<BlockForward> block_forward;
  /// Set by a caller whose last policy.distributions() into `batch` was at the next
  /// trpoUpdate's theta_old, on its batch's observations, into batch.old_distributions
  /// (the Trainer computes pi_old so): trpoUpdate then takes that forward pass instead
  /// of repeating it, with bit-identical results. trpoUpdate clears it on entry.
  bool batch_holds_theta_old = false;
};

/// L(theta) of the batch's surrogate and dL/dtheta (numParameters(), resized): one
/// forward and one backward pass over the whole batch, in `workspace` if given.
/// @throws std::invalid_argument on a batch or theta that does not fit the policy.
double surrogateGradient(const StochasticPolicy& policy, const TrpoBatch& batch,
                         const Eigen::Ref<const Eigen::VectorXd>& theta, Eigen::VectorXd* gradient,
                         TrpoWorkspace* workspace = nullptr);

/// One update. `theta` holds theta_old on entry (the parameters that produced
/// batch.old_distributions); on exit the new parameters if stats.accepted, else it is
/// left bit-identical. A failed step is a value, not an exception. `workspace`
/// (optional) keeps the buffers for the next call (see TrpoWorkspace).
/// @throws std::invalid_argument on a batch or theta that does not fit the policy, or
/// invalid settings.
TrpoStats trpoUpdate(const StochasticPolicy& policy, const TrpoBatch& batch,
                     const TrpoSettings& settings, Eigen::VectorXd* theta,
                     TrpoWorkspace* workspace = nullptr);

}  // namespace trpo_ros
