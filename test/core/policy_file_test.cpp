#include "trpo_ros/core/binary_io.h"
#include "trpo_ros/core/policy_file.h"

#include <dirent.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace trpo_ros {
namespace {

// An independent encoder written from docs/policy_file.md, so that a test fails if the
// library and the documentation disagree. It does not validate: malformed files are
// built from it. `offsets` records where each field starts.
struct DocEncoder {
  std::vector<std::uint8_t> bytes;
  std::map<std::string, std::size_t> offsets;

  void mark(const std::string& field) { offsets[field] = bytes.size(); }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF));
  }
  void f64(double v) {
    std::uint64_t b;
    std::memcpy(&b, &v, 8);
    for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<std::uint8_t>((b >> (8 * i)) & 0xFF));
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  void array(const Eigen::VectorXd& v) {
    u32(static_cast<std::uint32_t>(v.size()));
    for (Eigen::Index i = 0; i < v.size(); ++i) f64(v(i));
  }
};

// Bitwise CRC-32 (reflected polynomial 0xEDB88320), as zlib computes it.
std::uint32_t referenceCrc(const std::vector<std::uint8_t>& data, std::size_t size) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    c ^= data[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void putU32(std::vector<std::uint8_t>* bytes, std::size_t offset, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) (*bytes)[offset + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

DocEncoder docEncode(const PolicyFileContents& c, std::uint32_t version = 3) {
  DocEncoder e;
  for (char ch : std::string("TRPOPOLY")) e.bytes.push_back(static_cast<std::uint8_t>(ch));
  e.mark("version");
  e.u32(version);
  e.u32(c.policy_version);
  e.mark("task");
  e.str(c.task);
  e.u32(static_cast<std::uint32_t>(c.joint_names.size()));
  for (const auto& n : c.joint_names) e.str(n);
  e.str(c.architecture.distribution);
  e.mark("observation_size");
  e.u32(static_cast<std::uint32_t>(c.architecture.observation_size));
  e.u32(static_cast<std::uint32_t>(c.architecture.action_size));
  e.u32(static_cast<std::uint32_t>(c.architecture.hidden_sizes.size()));
  e.mark("hidden_sizes");
  for (int h : c.architecture.hidden_sizes) e.u32(static_cast<std::uint32_t>(h));
  e.f64(c.architecture.initial_log_std);
  e.f64(c.architecture.output_scale);
  e.mark("theta");
  e.array(c.theta);
  e.array(c.normalizer.mean);
  e.array(c.normalizer.std);
  e.f64(c.normalizer.count);
  e.f64(c.normalizer.clip);
  e.array(c.action_low);
  e.array(c.action_high);
  if (version >= 2) {
    e.mark("task_definition");
    e.str(c.recipe.task_definition);
    e.u32(static_cast<std::uint32_t>(c.recipe.actuator_names.size()));
    for (const auto& n : c.recipe.actuator_names) e.str(n);
    e.mark("actuator_gear");
    e.array(c.recipe.actuator_gear);
    e.f64(c.recipe.control_period);
  }
  if (version >= 3) {
    e.mark("actuator_joints");
    e.u32(static_cast<std::uint32_t>(c.recipe.actuator_joints.size()));
    for (const auto& n : c.recipe.actuator_joints) e.str(n);
  }
  e.mark("crc");
  e.u32(referenceCrc(e.bytes, e.bytes.size()));
  return e;
}

/// A Gaussian policy 3 -> 4 (tanh) -> 2: 4*(3+1) + 2*(4+1) + 2 log-stds = 28 parameters.
PolicyFileContents sampleContents() {
  PolicyFileContents c;
  c.task = "hopper";
  c.joint_names = {"thigh_joint", "leg_joint"};
  c.architecture.distribution = "gaussian";
  c.architecture.observation_size = 3;
  c.architecture.action_size = 2;
  c.architecture.hidden_sizes = {4};
  c.architecture.initial_log_std = -0.5;
  c.architecture.output_scale = 0.01;
  c.architecture.observation_clip = 5.0;
  c.theta.resize(28);
  for (int i = 0; i < 28; ++i) c.theta(i) = std::sin(1.0 + i) / 3.0;  // full 53-bit mantissas
  c.normalizer.mean = Eigen::Vector3d(0.1, -2.0 / 3.0, 1e-300);
  c.normalizer.std = Eigen::Vector3d(1.0 / 7.0, 0.0, 12.5);
  c.normalizer.count = 12345.0;
  c.normalizer.clip = 5.0;
  c.action_low = Eigen::Vector2d(-1.0, -0.4);
  c.action_high = Eigen::Vector2d(1.0, 0.4);
  c.policy_version = 42;
  c.recipe.task_definition = "name: hopper\nmodel: ../../urdf/hopper.xml\n";
  c.recipe.actuator_names = {"thigh_motor", "leg_motor"};
  c.recipe.actuator_gear = Eigen::Vector2d(200.0, 150.0);
  c.recipe.control_period = 0.008;
  c.recipe.actuator_joints = {"thigh_joint", "leg_joint"};
  return c;
}

bool bitEqual(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0);
}

class PolicyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/policy_file_test_XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    folder_ = pattern;
  }
  void TearDown() override {
    for (const std::string& name : listFolder()) ::unlink((folder_ + "/" + name).c_str());
    ::rmdir(folder_.c_str());
  }
  std::vector<std::string> listFolder() const {
    std::vector<std::string> names;
    DIR* dir = opendir(folder_.c_str());
    while (dirent* entry = readdir(dir)) {
      const std::string name = entry->d_name;
      if (name != "." && name != "..") names.push_back(name);
    }
    closedir(dir);
    return names;
  }
  std::string writeRaw(const std::vector<std::uint8_t>& bytes, const std::string& name) {
    const std::string path = folder_ + "/" + name;
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    return path;
  }
  /// Loading `bytes` must throw PolicyFileError naming the file and `fragment`.
  void expectRejected(const std::vector<std::uint8_t>& bytes, const std::string& fragment) {
    const std::string path = writeRaw(bytes, "bad.policy");
    try {
      loadPolicyFile(path);
      ADD_FAILURE() << "accepted a file that should fail with '" << fragment << "'";
    } catch (const PolicyFileError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(path, 0), 0u) << "message does not start with the file: " << message;
      EXPECT_NE(message.find(fragment), std::string::npos)
          << "expected '" << fragment << "' in: " << message;
    }
  }
  void expectRejected(const PolicyFileContents& contents, const std::string& fragment) {
    expectRejected(docEncode(contents).bytes, fragment);
  }

  std::string folder_;
};

TEST_F(PolicyFileTest, RoundTripIsBitExact) {
  const PolicyFileContents c = sampleContents();
  const std::string path = folder_ + "/hopper.policy";
  savePolicyFile(path, c);
  const PolicyFileContents d = loadPolicyFile(path);
  EXPECT_EQ(d.task, c.task);
  EXPECT_EQ(d.joint_names, c.joint_names);
  EXPECT_EQ(d.architecture.distribution, c.architecture.distribution);
  EXPECT_EQ(d.architecture.observation_size, 3);
  EXPECT_EQ(d.architecture.action_size, 2);
  EXPECT_EQ(d.architecture.hidden_sizes, c.architecture.hidden_sizes);
  EXPECT_EQ(d.architecture.initial_log_std, -0.5);
  EXPECT_EQ(d.architecture.output_scale, 0.01);
  EXPECT_EQ(d.architecture.observation_clip, 5.0);
  EXPECT_TRUE(bitEqual(d.theta, c.theta));
  EXPECT_TRUE(bitEqual(d.normalizer.mean, c.normalizer.mean));
  EXPECT_TRUE(bitEqual(d.normalizer.std, c.normalizer.std));
  EXPECT_EQ(d.normalizer.count, c.normalizer.count);
  EXPECT_EQ(d.normalizer.clip, c.normalizer.clip);
  EXPECT_TRUE(bitEqual(d.action_low, c.action_low));
  EXPECT_TRUE(bitEqual(d.action_high, c.action_high));
  EXPECT_EQ(d.policy_version, 42u);
  EXPECT_EQ(encodePolicyFile(d), encodePolicyFile(c));
}

TEST_F(PolicyFileTest, BytesFollowTheDocumentedLayout) {
  const PolicyFileContents c = sampleContents();
  const std::string path = folder_ + "/hopper.policy";
  savePolicyFile(path, c);
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> on_disk((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
  EXPECT_EQ(on_disk, docEncode(c).bytes);
  EXPECT_EQ(crc32(on_disk.data(), on_disk.size() - 4), referenceCrc(on_disk, on_disk.size() - 4));
}

TEST_F(PolicyFileTest, VersionTwoCarriesTheDeploymentRecipe) {
  const PolicyFileContents c = sampleContents();
  const PolicyFileContents d = decodePolicyFile(encodePolicyFile(c), "v2");
  EXPECT_EQ(d.recipe.task_definition, c.recipe.task_definition);
  EXPECT_EQ(d.recipe.actuator_names, c.recipe.actuator_names);
  EXPECT_TRUE(bitEqual(d.recipe.actuator_gear, c.recipe.actuator_gear));
  EXPECT_EQ(d.recipe.control_period, 0.008);

  PolicyFileContents bad = c;
  bad.recipe.actuator_gear = Eigen::VectorXd::Ones(3);
  EXPECT_THROW(encodePolicyFile(bad), PolicyFileError);
  bad = c;
  bad.recipe.control_period = -1.0;
  EXPECT_THROW(encodePolicyFile(bad), PolicyFileError);
  DocEncoder e = docEncode(c);
  putU32(&e.bytes, e.offsets.at("task_definition"), (1u << 20) + 1);
  expectRejected(e.bytes, "task definition is 1048577 bytes long, at most 1048576");
}

TEST_F(PolicyFileTest, VersionThreeCarriesTheActuatorJoints) {
  const PolicyFileContents c = sampleContents();
  const PolicyFileContents d = decodePolicyFile(encodePolicyFile(c), "v3");
  EXPECT_EQ(d.recipe.actuator_joints, c.recipe.actuator_joints);
  PolicyFileContents bad = c;
  bad.recipe.actuator_joints = {"thigh_joint"};
  try {
    encodePolicyFile(bad);
    FAIL() << "accepted 1 actuator joint for 2 actuators";
  } catch (const PolicyFileError& e) {
    EXPECT_NE(std::string(e.what()).find("actuator joints"), std::string::npos) << e.what();
  }
  PolicyFileContents none = c;  // unknown joints are allowed: an effort task needs none
  none.recipe.actuator_joints.clear();
  EXPECT_TRUE(decodePolicyFile(encodePolicyFile(none), "v3").recipe.actuator_joints.empty());
  // A version-2 file (no joints) still loads, and this build can still write one.
  const std::vector<std::uint8_t> v2 = docEncode(c, 2).bytes;
  EXPECT_EQ(encodePolicyFile(c, 2), v2);
  const PolicyFileContents old = decodePolicyFile(v2, "v2");
  EXPECT_EQ(old.recipe.actuator_names, c.recipe.actuator_names);
  EXPECT_TRUE(old.recipe.actuator_joints.empty());
}

TEST_F(PolicyFileTest, VersionOneFilesStillLoad) {
  // A version-1 file (written by the previous build, layout of docs/policy_file.md
  // without fields 21-25) loads with an empty recipe; this build can still write one.
  const PolicyFileContents c = sampleContents();
  const std::vector<std::uint8_t> v1 = docEncode(c, 1).bytes;
  EXPECT_EQ(encodePolicyFile(c, 1), v1);
  const PolicyFileContents d = decodePolicyFile(v1, "v1");
  EXPECT_TRUE(bitEqual(d.theta, c.theta));
  EXPECT_EQ(d.task, c.task);
  EXPECT_EQ(d.policy_version, 42u);
  EXPECT_TRUE(d.recipe.task_definition.empty());
  EXPECT_TRUE(d.recipe.actuator_names.empty());
  EXPECT_EQ(d.recipe.actuator_gear.size(), 0);
  EXPECT_EQ(d.recipe.control_period, 0.0);
}

TEST_F(PolicyFileTest, CategoricalAndLinearPoliciesRoundTrip) {
  PolicyFileContents c = sampleContents();
  c.architecture.distribution = "categorical";
  c.architecture.action_size = 3;
  c.architecture.hidden_sizes = {};
  c.theta = Eigen::VectorXd::LinSpaced(3 * 4, -1.0, 1.0);  // 3 x (3 + 1), no log-std
  c.action_low.resize(0);
  c.action_high.resize(0);
  const std::string path = folder_ + "/cartpole.policy";
  savePolicyFile(path, c);
  const PolicyFileContents d = loadPolicyFile(path);
  EXPECT_EQ(d.architecture.distribution, "categorical");
  EXPECT_TRUE(d.architecture.hidden_sizes.empty());
  EXPECT_TRUE(bitEqual(d.theta, c.theta));
  EXPECT_EQ(d.action_low.size(), 0);
}

TEST_F(PolicyFileTest, SaveReplacesAtomicallyAndLeavesNoTemporaryFile) {
  const std::string path = folder_ + "/p.policy";
  PolicyFileContents c = sampleContents();
  savePolicyFile(path, c);
  c.policy_version = 43;
  savePolicyFile(path, c);
  EXPECT_EQ(loadPolicyFile(path).policy_version, 43u);
  EXPECT_EQ(listFolder(), std::vector<std::string>{"p.policy"});

  // An invalid policy is never written: the old file stays, no temporary appears.
  c.theta(3) = std::numeric_limits<double>::quiet_NaN();
  try {
    savePolicyFile(path, c);
    ADD_FAILURE() << "saved a NaN theta";
  } catch (const PolicyFileError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("theta[3] is not finite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(loadPolicyFile(path).policy_version, 43u);
  EXPECT_EQ(listFolder(), std::vector<std::string>{"p.policy"});

  EXPECT_THROW(savePolicyFile(folder_ + "/missing_folder/p.policy", sampleContents()),
               PolicyFileError);
}

TEST_F(PolicyFileTest, RejectsMissingFile) {
  try {
    loadPolicyFile(folder_ + "/nothing.policy");
    ADD_FAILURE();
  } catch (const PolicyFileError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing.policy: cannot open"), std::string::npos)
        << e.what();
  }
}

TEST_F(PolicyFileTest, RejectsStructuralDamage) {
  const std::vector<std::uint8_t> good = docEncode(sampleContents()).bytes;
  std::vector<std::uint8_t> b = good;
  b[0] = 'X';
  expectRejected(b, "wrong magic");

  expectRejected(docEncode(sampleContents(), 4).bytes, "unsupported format version 4");

  expectRejected(std::vector<std::uint8_t>(good.begin(), good.begin() + 5), "truncated: magic");
  const std::size_t theta_at = docEncode(sampleContents()).offsets.at("theta");
  expectRejected(std::vector<std::uint8_t>(good.begin(), good.begin() + theta_at + 4 + 8 * 10),
                 "truncated: theta");
  expectRejected(std::vector<std::uint8_t>(good.begin(), good.end() - 2), "truncated: CRC-32");
  expectRejected(std::vector<std::uint8_t>(), "truncated");

  b = good;
  b.push_back(0);
  expectRejected(b, "1 trailing bytes");

  b = good;
  b[theta_at + 4 + 3] ^= 0x10;  // one flipped bit in theta
  expectRejected(b, "checksum mismatch");
}

TEST_F(PolicyFileTest, RejectsOversizedCountsBeforeAllocating) {
  const DocEncoder e = docEncode(sampleContents());
  std::vector<std::uint8_t> b = e.bytes;
  putU32(&b, e.offsets.at("task"), 5000);
  expectRejected(b, "task name is 5000 bytes long, at most 4096");

  b = e.bytes;
  putU32(&b, e.offsets.at("theta"), 0xFFFFFFFFu);
  expectRejected(b, "theta has 4294967295 entries, at most 100000000");

  b = e.bytes;
  putU32(&b, e.offsets.at("theta"), 90000000);  // within the bound, beyond the file
  expectRejected(b, "truncated: theta needs 720000000 bytes");

  b = e.bytes;
  putU32(&b, e.offsets.at("observation_size"), 2000000);
  expectRejected(b, "observation_size is 2000000");

  b = e.bytes;
  putU32(&b, e.offsets.at("hidden_sizes"), 0);
  expectRejected(b, "hidden_sizes[0] is 0");

  PolicyFileContents c = sampleContents();
  c.architecture.hidden_sizes = {1000000, 1000000};
  c.theta.resize(0);
  expectRejected(c, "parameters, at most 100000000");
}

TEST_F(PolicyFileTest, RejectsNonFiniteNumbers) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  PolicyFileContents c = sampleContents();
  c.theta(27) = nan;
  expectRejected(c, "theta[27] is not finite");
  c = sampleContents();
  c.normalizer.mean(1) = inf;
  expectRejected(c, "normalizer mean[1] is not finite");
  c = sampleContents();
  c.normalizer.std(0) = -inf;
  expectRejected(c, "normalizer std[0] is not finite");
  c = sampleContents();
  c.normalizer.count = nan;
  expectRejected(c, "normalizer count is not finite");
  c = sampleContents();
  c.action_high(1) = inf;
  expectRejected(c, "action_high[1] is not finite");
  c = sampleContents();
  c.architecture.initial_log_std = nan;
  expectRejected(c, "initial_log_std is not finite");
}

TEST_F(PolicyFileTest, RejectsInconsistentSizesAndValues) {
  PolicyFileContents c = sampleContents();
  c.theta.conservativeResize(27);
  expectRejected(c, "theta (for this architecture) has 27 entries, expected 28");
  c = sampleContents();
  c.normalizer.mean.conservativeResize(2);
  expectRejected(c, "normalizer mean (observation_size) has 2 entries, expected 3");
  c = sampleContents();
  c.normalizer.std.conservativeResize(4);
  expectRejected(c, "normalizer std (observation_size) has 4 entries, expected 3");
  c = sampleContents();
  c.action_low.conservativeResize(1);
  c.action_high.conservativeResize(1);
  expectRejected(c, "action_low (action_size) has 1 entries, expected 2");
  c = sampleContents();
  c.action_high.conservativeResize(1);
  expectRejected(c, "action_high (as action_low) has 1 entries, expected 2");
  c = sampleContents();
  c.action_low(0) = 2.0;
  expectRejected(c, "action_low[0] = 2.000000 exceeds action_high[0]");
  c = sampleContents();
  c.normalizer.std(2) = -1.0;
  expectRejected(c, "normalizer std[2] is negative");
  c = sampleContents();
  c.normalizer.clip = 0.0;
  expectRejected(c, "normalizer clip must be positive");
  c = sampleContents();
  c.architecture.distribution = "beta";
  expectRejected(c, "unknown distribution 'beta'");
  c = sampleContents();
  c.architecture.distribution = "categorical";
  c.architecture.action_size = 1;
  expectRejected(c, "action_size is 1, must be in [2, 1000000]");
}

TEST(PolicyFileConversion, PolicyToContentsAndBack) {
  PolicyArchitecture a;
  a.distribution = "gaussian";
  a.observation_size = 3;
  a.action_size = 2;
  a.hidden_sizes = {5};
  a.initial_log_std = -0.3;
  StochasticPolicy original(a, 7);
  original.normalizer().update(Eigen::MatrixXd::Random(3, 20) * 4.0);

  PolicyFileContents c = policyFileContents(original);
  c.task = "t";
  c.action_low = Eigen::Vector2d(-1, -1);
  c.action_high = Eigen::Vector2d(1, 1);
  ASSERT_EQ(c.theta.size(), static_cast<Eigen::Index>(policyParameterCount(a)));
  StochasticPolicy copy = makePolicy(decodePolicyFile(encodePolicyFile(c), "memory"));

  EXPECT_TRUE(bitEqual(copy.theta(), original.theta()));
  EXPECT_TRUE(bitEqual(copy.normalizer().mean(), original.normalizer().mean()));
  EXPECT_TRUE(bitEqual(copy.normalizer().stddev(), original.normalizer().stddev()));
  EXPECT_EQ(copy.architecture().hidden_sizes, a.hidden_sizes);
  // Same raw observation, same noise: the same action, to the bit.
  const Eigen::Vector3d observation(0.3, -7.0, 2.0);
  const Eigen::Vector2d noise(0.5, -1.5);
  Eigen::VectorXd d1(4), d2(4), a1(2), a2(2);
  original.act(observation, noise, d1, a1);
  copy.act(observation, noise, d2, a2);
  EXPECT_TRUE(bitEqual(a1, a2));
  EXPECT_TRUE(bitEqual(d1, d2));

  c.theta.conservativeResize(3);
  EXPECT_THROW(makePolicy(c), PolicyFileError);
}

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
