#include "trpo_ros/core/mlp.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "numerical_checks.h"

namespace trpo_ros {
namespace {

using testing::AllocationCounter;
using testing::finiteDifferenceDirectional;
using testing::finiteDifferenceGradient;
using testing::randomMatrix;
using testing::randomVector;
using testing::relativeError;

TEST(Mlp, ParameterCountsOfThePaperAndReferenceNetworks) {
  // Swimmer, one hidden layer of 30: 10*30+30 + 30*2+2 (the paper's 364 omits biases).
  EXPECT_EQ(Mlp(MlpLayout{10, {30}, 2}).numParameters(), 392);
  // Hopper, 50 hidden units.
  EXPECT_EQ(Mlp(MlpLayout{12, {50}, 3}).numParameters(), 12 * 50 + 50 + 50 * 3 + 3);
  // Cart-pole's linear policy: an affine map.
  const Mlp linear(MlpLayout{4, {}, 1});
  EXPECT_EQ(linear.numParameters(), 5);
  EXPECT_EQ(linear.numLayers(), 1);
  // 64-64 tanh on Hopper-v4 sizes.
  EXPECT_EQ(Mlp(MlpLayout{11, {64, 64}, 3}).numParameters(),
            11 * 64 + 64 + 64 * 64 + 64 + 64 * 3 + 3);
}

TEST(Mlp, RejectsBadSizes) {
  EXPECT_THROW(Mlp(MlpLayout{0, {}, 1}), std::invalid_argument);
  EXPECT_THROW(Mlp(MlpLayout{3, {0}, 1}), std::invalid_argument);
  EXPECT_THROW(Mlp(MlpLayout{3, {4}, 0}), std::invalid_argument);
  const Mlp mlp(MlpLayout{3, {4}, 2});
  Eigen::MatrixXd out;
  EXPECT_THROW(mlp.forward(Eigen::VectorXd::Zero(5), Eigen::MatrixXd::Zero(3, 2), &out),
               std::invalid_argument);
  EXPECT_THROW(
      mlp.forward(Eigen::VectorXd::Zero(mlp.numParameters()), Eigen::MatrixXd::Zero(2, 2), &out),
      std::invalid_argument);
}

TEST(Mlp, ForwardMatchesTheFormulaByHand) {
  const Mlp mlp(MlpLayout{2, {3}, 1});
  const Eigen::VectorXd theta = randomVector(mlp.numParameters(), 1);
  const Eigen::MatrixXd x = randomMatrix(2, 4, 2);
  Eigen::MatrixXd y;
  mlp.forward(theta, x, &y);
  // Layout: W0 (3x2, column-major), b0 (3), W1 (1x3), b1 (1).
  const Eigen::Map<const Eigen::MatrixXd> w0(theta.data(), 3, 2);
  const Eigen::Map<const Eigen::VectorXd> b0(theta.data() + 6, 3);
  const Eigen::Map<const Eigen::MatrixXd> w1(theta.data() + 9, 1, 3);
  const double b1 = theta(12);
  ASSERT_EQ(y.rows(), 1);
  ASSERT_EQ(y.cols(), 4);
  for (int n = 0; n < 4; ++n) {
    const Eigen::VectorXd h = (w0 * x.col(n) + b0).array().tanh().matrix();
    EXPECT_NEAR(y(0, n), (w1 * h)(0) + b1, 1e-14);
  }
}

TEST(Mlp, InitializeIsDeterministicWithNormcRowsAndZeroBiases) {
  const Mlp mlp(MlpLayout{5, {7, 6}, 3});
  Eigen::VectorXd a, b, c;
  mlp.initialize(42, 0.01, &a);
  mlp.initialize(42, 0.01, &b);
  mlp.initialize(43, 0.01, &c);
  EXPECT_EQ(a, b);
  EXPECT_GT((a - c).norm(), 0.1);
  for (int l = 0; l < mlp.numLayers(); ++l) {
    const int rows = mlp.layerOutputSize(l);
    const int cols = mlp.layerInputSize(l);
    const Eigen::Map<const Eigen::MatrixXd> w(a.data() + mlp.weightOffset(l), rows, cols);
    const double expected = (l + 1 == mlp.numLayers()) ? 0.01 : 1.0;
    for (int i = 0; i < rows; ++i) EXPECT_NEAR(w.row(i).norm(), expected, 1e-12);
    EXPECT_EQ(a.segment(mlp.weightOffset(l) + rows * cols, rows).cwiseAbs().maxCoeff(), 0.0);
  }
}

// sb3's ortho_init on a walker-shaped policy: 17 inputs to 64 (more outputs than inputs:
// orthonormal columns), 64 to 64, 64 to 6 (orthonormal rows), each times its gain.
TEST(Mlp, OrthogonalInitializeHasOrthonormalRowsOrColumnsTimesTheGain) {
  const Mlp mlp(MlpLayout{17, {64, 64}, 6});
  Eigen::VectorXd a, b, c, normc;
  mlp.initialize(7, 0.01, &a, WeightInit::kOrthogonal);
  mlp.initialize(7, 0.01, &b, WeightInit::kOrthogonal);
  mlp.initialize(8, 0.01, &c, WeightInit::kOrthogonal);
  mlp.initialize(7, 0.01, &normc);
  EXPECT_EQ(a, b);
  EXPECT_GT((a - c).norm(), 0.1);
  EXPECT_GT((a - normc).norm(), 0.1);
  for (int l = 0; l < mlp.numLayers(); ++l) {
    const int rows = mlp.layerOutputSize(l);
    const int cols = mlp.layerInputSize(l);
    const Eigen::Map<const Eigen::MatrixXd> w(a.data() + mlp.weightOffset(l), rows, cols);
    const double gain = (l + 1 == mlp.numLayers()) ? 0.01 : std::sqrt(2.0);
    const Eigen::MatrixXd gram =
        rows <= cols ? Eigen::MatrixXd(w * w.transpose()) : Eigen::MatrixXd(w.transpose() * w);
    const Eigen::MatrixXd expected =
        gain * gain * Eigen::MatrixXd::Identity(gram.rows(), gram.cols());
    EXPECT_LT((gram - expected).cwiseAbs().maxCoeff(), 1e-12 * gain * gain) << "layer " << l;
    EXPECT_EQ(a.segment(mlp.weightOffset(l) + rows * cols, rows).cwiseAbs().maxCoeff(), 0.0);
  }
}

class MlpProducts : public ::testing::TestWithParam<MlpLayout> {};

TEST_P(MlpProducts, VjpMatchesFiniteDifferences) {
  const Mlp mlp(GetParam());
  const Eigen::VectorXd theta = randomVector(mlp.numParameters(), 3, 0.7);
  const Eigen::MatrixXd x = randomMatrix(mlp.inputSize(), 6, 4, 1.5);
  const Eigen::MatrixXd c = randomMatrix(mlp.outputSize(), 6, 5);
  MlpWorkspace ws;
  Eigen::MatrixXd y;
  mlp.forward(theta, x, &ws, &y);
  Eigen::VectorXd gradient;
  Eigen::MatrixXd input_gradient;
  mlp.vjp(theta, c, &ws, &gradient, &input_gradient);

  const Eigen::VectorXd fd_theta = finiteDifferenceGradient(
      [&](const Eigen::VectorXd& t) {
        Eigen::MatrixXd out;
        mlp.forward(t, x, &out);
        return (out.array() * c.array()).sum();
      },
      theta);
  EXPECT_LT(relativeError(gradient, fd_theta), 1e-7);

  const Eigen::Map<const Eigen::VectorXd> x_flat(x.data(), x.size());
  const Eigen::VectorXd fd_x = finiteDifferenceGradient(
      [&](const Eigen::VectorXd& flat) {
        Eigen::MatrixXd out;
        mlp.forward(theta, Eigen::Map<const Eigen::MatrixXd>(flat.data(), x.rows(), x.cols()),
                    &out);
        return (out.array() * c.array()).sum();
      },
      x_flat);
  const Eigen::Map<const Eigen::VectorXd> input_flat(input_gradient.data(), input_gradient.size());
  EXPECT_LT(relativeError(input_flat, fd_x), 1e-7);
}

TEST_P(MlpProducts, JvpMatchesFiniteDifferencesAndIsTheAdjointOfVjp) {
  const Mlp mlp(GetParam());
  const Eigen::VectorXd theta = randomVector(mlp.numParameters(), 6, 0.7);
  const Eigen::VectorXd v = randomVector(mlp.numParameters(), 7);
  const Eigen::MatrixXd x = randomMatrix(mlp.inputSize(), 5, 8, 1.5);
  MlpWorkspace ws;
  Eigen::MatrixXd y, jv;
  mlp.forward(theta, x, &ws, &y);
  mlp.jvp(theta, v, &ws, &jv);
  const Eigen::MatrixXd fd = finiteDifferenceDirectional(
      [&](const Eigen::VectorXd& t) {
        Eigen::MatrixXd out;
        mlp.forward(t, x, &out);
        return out;
      },
      theta, v);
  EXPECT_LT(relativeError(jv, fd), 1e-7);

  // <c, J v> = <J^T c, v> to rounding.
  const Eigen::MatrixXd c = randomMatrix(mlp.outputSize(), 5, 9);
  Eigen::VectorXd jtc;
  mlp.vjp(theta, c, &ws, &jtc);
  EXPECT_NEAR((c.array() * jv.array()).sum(), jtc.dot(v), 1e-10 * (1.0 + std::abs(jtc.dot(v))));
}

INSTANTIATE_TEST_SUITE_P(Layouts, MlpProducts,
                         ::testing::Values(MlpLayout{4, {}, 1}, MlpLayout{3, {5}, 2},
                                           MlpLayout{4, {6, 5}, 3}));

TEST(Mlp, SinglePrecisionAgreesWithDoubleAndAllocatesNothing) {
  const Mlp mlp(MlpLayout{11, {64, 64}, 3});
  const Eigen::VectorXd theta = randomVector(mlp.numParameters(), 20, 0.2);
  const Eigen::VectorXd v = randomVector(mlp.numParameters(), 21);
  const Eigen::MatrixXd x = randomMatrix(11, 700, 22);
  const Eigen::MatrixXd c = randomMatrix(3, 700, 23);
  MlpWorkspace ws;
  Eigen::MatrixXd y, jv;
  Eigen::VectorXd g;
  mlp.forward(theta, x, &ws, &y);
  mlp.jvp(theta, v, &ws, &jv);
  mlp.vjp(theta, c, &ws, &g);
  const Eigen::VectorXf theta_f = theta.cast<float>();
  const Eigen::VectorXf v_f = v.cast<float>();
  const Eigen::MatrixXf x_f = x.cast<float>();
  const Eigen::MatrixXf c_f = c.cast<float>();
  MlpWorkspaceF ws_f;
  Eigen::MatrixXf y_f, jv_f;
  Eigen::VectorXf g_f;
  mlp.forward(theta_f, x_f, &ws_f, &y_f);
  mlp.jvp(theta_f, v_f, &ws_f, &jv_f);
  mlp.vjp(theta_f, c_f, &ws_f, &g_f);
  EXPECT_LT(relativeError(y_f.cast<double>(), y), 1e-5);
  EXPECT_LT(relativeError(jv_f.cast<double>(), jv), 1e-5);
  EXPECT_LT(relativeError(g_f.cast<double>(), g), 1e-5);
  AllocationCounter counter;
  mlp.forward(theta_f, x_f, &ws_f, &y_f);
  mlp.jvp(theta_f, v_f, &ws_f, &jv_f);
  mlp.vjp(theta_f, c_f, &ws_f, &g_f);
  EXPECT_EQ(counter.count(), 0);
}

TEST(Mlp, ProductsNeedAMatchingForwardPass) {
  const Mlp mlp(MlpLayout{3, {4}, 2});
  const Eigen::VectorXd theta = randomVector(mlp.numParameters(), 10);
  MlpWorkspace ws;
  Eigen::VectorXd g;
  Eigen::MatrixXd jv;
  EXPECT_THROW(mlp.vjp(theta, Eigen::MatrixXd::Zero(2, 3), &ws, &g), std::invalid_argument);
  EXPECT_THROW(mlp.jvp(theta, theta, &ws, &jv), std::invalid_argument);
  Eigen::MatrixXd y;
  mlp.forward(theta, randomMatrix(3, 3, 11), &ws, &y);
  EXPECT_THROW(mlp.vjp(theta, Eigen::MatrixXd::Zero(2, 4), &ws, &g), std::invalid_argument);
  EXPECT_NO_THROW(mlp.vjp(theta, Eigen::MatrixXd::Zero(2, 3), &ws, &g));
}

TEST(Mlp, ProductsAllocateNothingOnceSized) {
  const Mlp mlp(MlpLayout{11, {64, 64}, 3});
  const Eigen::VectorXd theta = randomVector(mlp.numParameters(), 12, 0.2);
  const Eigen::VectorXd v = randomVector(mlp.numParameters(), 13);
  const Eigen::MatrixXd x = randomMatrix(11, 2500, 14);
  const Eigen::MatrixXd c = randomMatrix(3, 2500, 15);
  MlpWorkspace ws;
  Eigen::MatrixXd y, jv;
  Eigen::VectorXd g;
  mlp.forward(theta, x, &ws, &y);
  mlp.jvp(theta, v, &ws, &jv);
  mlp.vjp(theta, c, &ws, &g);
  AllocationCounter counter;
  mlp.forward(theta, x, &ws, &y);
  mlp.jvp(theta, v, &ws, &jv);
  mlp.vjp(theta, c, &ws, &g);
  EXPECT_EQ(counter.count(), 0);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
