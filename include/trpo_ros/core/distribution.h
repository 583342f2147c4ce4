#pragma once
/// @file distribution.h
/// Action distributions of a stochastic policy, in terms of their parameter vector p
/// (what the network outputs). Batches: one sample per column; params D x N, actions
/// A x N. Every method is const and thread-safe.

#include <memory>
#include <string>

#include <Eigen/Core>

namespace trpo_ros {

/// Interface shared by the diagonal Gaussian and the categorical distribution.
class Distribution {
 public:
  virtual ~Distribution() = default;

  virtual std::string name() const = 0;  ///< "gaussian" or "categorical"
  virtual int paramSize() const = 0;     ///< D: floats of p per sample
  virtual int actionSize() const = 0;    ///< A: floats per action
  virtual int noiseSize() const = 0;     ///< floats of explicit noise per sample
  virtual bool isDiscrete() const = 0;

  /// log pi(a_n | p_n), N (resized).
  virtual void logProb(const Eigen::Ref<const Eigen::MatrixXd>& params,
                       const Eigen::Ref<const Eigen::MatrixXd>& actions,
                       Eigen::VectorXd* log_prob) const = 0;
  /// d log pi(a_n | p_n) / d p_n, D x N (resized).
  virtual void logProbGradient(const Eigen::Ref<const Eigen::MatrixXd>& params,
                               const Eigen::Ref<const Eigen::MatrixXd>& actions,
                               Eigen::MatrixXd* gradient) const = 0;
  /// Entropy H(p_n) in nats, N (resized).
  virtual void entropy(const Eigen::Ref<const Eigen::MatrixXd>& params,
                       Eigen::VectorXd* entropy) const = 0;
  /// KL(old_n || new_n) in nats, closed form, N (resized).
  virtual void kl(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
                  const Eigen::Ref<const Eigen::MatrixXd>& new_params,
                  Eigen::VectorXd* kl) const = 0;
  /// d KL(old_n || new_n) / d new_n, D x N (resized).
  virtual void klGradient(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
                          const Eigen::Ref<const Eigen::MatrixXd>& new_params,
                          Eigen::MatrixXd* gradient) const = 0;
  /// Fisher matrix of the parameters applied per sample: out_n = M(p_n) v_n, D x N
  /// (resized). M(p) = d^2 KL(p || q) / dq^2 at q = p. Allocates nothing once sized.
  virtual void fisherProduct(const Eigen::Ref<const Eigen::MatrixXd>& params,
                             const Eigen::Ref<const Eigen::MatrixXd>& vectors,
                             Eigen::MatrixXd* out) const = 0;
  /// Single-precision fisherProduct (same contract), for the float Fisher-vector product.
  virtual void fisherProduct(const Eigen::Ref<const Eigen::MatrixXf>& params,
                             const Eigen::Ref<const Eigen::MatrixXf>& vectors,
                             Eigen::MatrixXf* out) const = 0;
  /// M(p) as an explicit D x D matrix, for tests.
  virtual Eigen::MatrixXd fisherMatrix(const Eigen::Ref<const Eigen::VectorXd>& params) const = 0;

  /// Draws an action from p with caller-supplied noise (noiseSize() floats), so that
  /// common random numbers work. action: actionSize() floats. Allocates nothing.
  virtual void sample(const Eigen::Ref<const Eigen::VectorXd>& params,
                      const Eigen::Ref<const Eigen::VectorXd>& noise,
                      Eigen::Ref<Eigen::VectorXd> action) const = 0;
  /// Most likely action: the mean (Gaussian) or the argmax (categorical).
  virtual void mode(const Eigen::Ref<const Eigen::VectorXd>& params,
                    Eigen::Ref<Eigen::VectorXd> action) const = 0;

 protected:
  void checkParams(const Eigen::Ref<const Eigen::MatrixXd>& params, const char* what) const {
    checkParamRows(params.rows(), what);
  }
  void checkParamRows(Eigen::Index rows, const char* what) const;
  void checkActions(const Eigen::Ref<const Eigen::MatrixXd>& params,
                    const Eigen::Ref<const Eigen::MatrixXd>& actions) const;
};

/// Diagonal Gaussian over R^d. p = [mu (d); log_sigma (d)], D = 2d, A = d, noise d.
///   log pi(a) = -sum_i [ (a_i - mu_i)^2 / (2 sigma_i^2) + log_sigma_i + log(2 pi)/2 ]
///   H = sum_i [ log_sigma_i + (1 + log(2 pi))/2 ]
///   KL(o||n) = sum_i [ ls_n - ls_o + (sigma_o^2 + (mu_o - mu_n)^2) / (2 sigma_n^2) - 1/2 ]
///   M = diag(1/sigma^2 (for mu), 2 (for log_sigma))
///   sample: a = mu + exp(log_sigma) * noise, noise ~ N(0, I_d)
class DiagonalGaussian : public Distribution {
 public:
  /// @throws std::invalid_argument if dimension < 1.
  explicit DiagonalGaussian(int dimension);

  std::string name() const override { return "gaussian"; }
  int paramSize() const override { return 2 * dimension_; }
  int actionSize() const override { return dimension_; }
  int noiseSize() const override { return dimension_; }
  bool isDiscrete() const override { return false; }

  void logProb(const Eigen::Ref<const Eigen::MatrixXd>& params,
               const Eigen::Ref<const Eigen::MatrixXd>& actions,
               Eigen::VectorXd* log_prob) const override;
  void logProbGradient(const Eigen::Ref<const Eigen::MatrixXd>& params,
                       const Eigen::Ref<const Eigen::MatrixXd>& actions,
                       Eigen::MatrixXd* gradient) const override;
  void entropy(const Eigen::Ref<const Eigen::MatrixXd>& params,
               Eigen::VectorXd* entropy) const override;
  void kl(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
          const Eigen::Ref<const Eigen::MatrixXd>& new_params, Eigen::VectorXd* kl) const override;
  void klGradient(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
                  const Eigen::Ref<const Eigen::MatrixXd>& new_params,
                  Eigen::MatrixXd* gradient) const override;
  void fisherProduct(const Eigen::Ref<const Eigen::MatrixXd>& params,
                     const Eigen::Ref<const Eigen::MatrixXd>& vectors,
                     Eigen::MatrixXd* out) const override;
  void fisherProduct(const Eigen::Ref<const Eigen::MatrixXf>& params,
                     const Eigen::Ref<const Eigen::MatrixXf>& vectors,
                     Eigen::MatrixXf* out) const override;
  Eigen::MatrixXd fisherMatrix(const Eigen::Ref<const Eigen::VectorXd>& params) const override;
  void sample(const Eigen::Ref<const Eigen::VectorXd>& params,
              const Eigen::Ref<const Eigen::VectorXd>& noise,
              Eigen::Ref<Eigen::VectorXd> action) const override;
  void mode(const Eigen::Ref<const Eigen::VectorXd>& params,
            Eigen::Ref<Eigen::VectorXd> action) const override;

 private:
  int dimension_;
};

/// Categorical over n actions. p = logits z (n), D = n, A = 1 (the action index stored
/// as a float), noise 1 (uniform in [0, 1)). With pi = softmax(z):
///   log pi(k) = z_k - logsumexp(z);  H = -sum_k pi_k log pi_k
///   KL(o||n) = sum_k pi_o,k (log pi_o,k - log pi_n,k);  M = diag(pi) - pi pi^T
///   sample: the smallest k with u < sum_{j<=k} pi_j (inverse CDF), u ~ U[0, 1)
class Categorical : public Distribution {
 public:
  /// @throws std::invalid_argument if num_actions < 2.
  explicit Categorical(int num_actions);

  std::string name() const override { return "categorical"; }
  int paramSize() const override { return num_actions_; }
  int actionSize() const override { return 1; }
  int noiseSize() const override { return 1; }
  bool isDiscrete() const override { return true; }
  int numActions() const { return num_actions_; }

  void logProb(const Eigen::Ref<const Eigen::MatrixXd>& params,
               const Eigen::Ref<const Eigen::MatrixXd>& actions,
               Eigen::VectorXd* log_prob) const override;
  void logProbGradient(const Eigen::Ref<const Eigen::MatrixXd>& params,
                       const Eigen::Ref<const Eigen::MatrixXd>& actions,
                       Eigen::MatrixXd* gradient) const override;
  void entropy(const Eigen::Ref<const Eigen::MatrixXd>& params,
               Eigen::VectorXd* entropy) const override;
  void kl(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
          const Eigen::Ref<const Eigen::MatrixXd>& new_params, Eigen::VectorXd* kl) const override;
  void klGradient(const Eigen::Ref<const Eigen::MatrixXd>& old_params,
                  const Eigen::Ref<const Eigen::MatrixXd>& new_params,
                  Eigen::MatrixXd* gradient) const override;
  void fisherProduct(const Eigen::Ref<const Eigen::MatrixXd>& params,
                     const Eigen::Ref<const Eigen::MatrixXd>& vectors,
                     Eigen::MatrixXd* out) const override;
  void fisherProduct(const Eigen::Ref<const Eigen::MatrixXf>& params,
                     const Eigen::Ref<const Eigen::MatrixXf>& vectors,
                     Eigen::MatrixXf* out) const override;
  Eigen::MatrixXd fisherMatrix(const Eigen::Ref<const Eigen::VectorXd>& params) const override;
  void sample(const Eigen::Ref<const Eigen::VectorXd>& params,
              const Eigen::Ref<const Eigen::VectorXd>& noise,
              Eigen::Ref<Eigen::VectorXd> action) const override;
  void mode(const Eigen::Ref<const Eigen::VectorXd>& params,
            Eigen::Ref<Eigen::VectorXd> action) const override;

  /// Action index stored in a float; @throws std::invalid_argument if it is not an
  /// integer in [0, numActions()).
  int actionIndex(double action) const;

 private:
  int num_actions_;
};

/// "gaussian" (size = action dimensions) or "categorical" (size = number of actions).
/// @throws std::invalid_argument for any other name.
std::shared_ptr<const Distribution> makeDistribution(const std::string& name, int size);

}  // namespace trpo_ros
