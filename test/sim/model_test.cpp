// The project's hopper, walker2d, swimmer and ant against the published benchmark models
// (Gymnasium v4, ../shared/reference/gymnasium-mujoco, or the folder named by the
// environment variable TRPO_GYMNASIUM_REFERENCE): (a) the compiled models agree in
// every physical parameter to 1e-9, (b) the same controls from the same state give the
// same qpos and qvel to 1e-6 over 100 environment steps.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include "trpo_ros/sim/environment.h"
#include "trpo_ros/sim/random.h"

namespace trpo_ros {
namespace {

const std::string kReferenceDir = std::getenv("TRPO_GYMNASIUM_REFERENCE") != nullptr
                                       ? std::getenv("TRPO_GYMNASIUM_REFERENCE")
                                       : TRPO_SOURCE_DIR "/../shared/reference/gymnasium-mujoco";

// A benchmark task, our model of it and the reference model's file name.
struct Benchmark {
  const char* task;
  const char* model;      // relative to the source tree
  const char* reference;  // file in kReferenceDir; its robot name is the file stem
};
constexpr double kParameterTolerance = 1e-9;
constexpr double kTrajectoryTolerance = 1e-6;

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// The reference file: kReferenceDir's, else the copy kept in test/sim/data/gymnasium
// (Gymnasium's ant.xml, which the shared reference folder lacks).
std::string referencePath(const Benchmark& benchmark) {
  const std::string shared = kReferenceDir + "/" + benchmark.reference;
  if (std::ifstream(shared).good()) return shared;
  return std::string(TRPO_SOURCE_DIR) + "/test/sim/data/gymnasium/" + benchmark.reference;
}

bool referenceAvailable(const Benchmark& benchmark) {
  return std::ifstream(referencePath(benchmark)).good();
}

ModelPtr load(const std::string& path) {
  char error[1024] = "";
  ModelPtr model(mj_loadXML(path.c_str(), nullptr, error, sizeof(error)));
  EXPECT_TRUE(model) << path << ": " << error;
  return model;
}

// Compares n consecutive numbers of two arrays, naming the field and the index.
void expectNear(const char* field, const mjtNum* ours, const mjtNum* reference, int n) {
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(ours[i], reference[i], kParameterTolerance) << field << "[" << i << "]";
  }
}

template <class T>
void expectEqual(const char* field, const T* ours, const T* reference, int n) {
  for (int i = 0; i < n; ++i) EXPECT_EQ(ours[i], reference[i]) << field << "[" << i << "]";
}

// Quaternions q and -q are the same rotation.
void expectSameRotation(const char* field, const mjtNum* ours, const mjtNum* reference, int count) {
  for (int i = 0; i < count; ++i) {
    const mjtNum* a = ours + 4 * i;
    const mjtNum* b = reference + 4 * i;
    const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    const double sign = dot < 0 ? -1.0 : 1.0;
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(a[j], sign * b[j], kParameterTolerance) << field << "[" << i << "][" << j << "]";
    }
  }
}

void expectSameNames(int type, int count, const mjModel* ours, const mjModel* reference) {
  for (int i = 0; i < count; ++i) {
    const char* a = mj_id2name(ours, type, i);
    const char* b = mj_id2name(reference, type, i);
    EXPECT_EQ(std::string(a ? a : ""), std::string(b ? b : "")) << "object type " << type << " #" << i;
  }
}

void compareModels(const mjModel* a, const mjModel* b) {
  // Sizes.
  ASSERT_EQ(a->nq, b->nq);
  ASSERT_EQ(a->nv, b->nv);
  ASSERT_EQ(a->nu, b->nu);
  ASSERT_EQ(a->na, b->na);
  ASSERT_EQ(a->nbody, b->nbody);
  ASSERT_EQ(a->njnt, b->njnt);
  ASSERT_EQ(a->ngeom, b->ngeom);
  ASSERT_EQ(a->nmocap, b->nmocap);
  ASSERT_EQ(a->neq, b->neq);
  ASSERT_EQ(a->ntendon, b->ntendon);
  ASSERT_EQ(a->nsensor, b->nsensor);

  // Options: timestep, integrator, solver, medium, gravity, flags.
  EXPECT_NEAR(a->opt.timestep, b->opt.timestep, kParameterTolerance);
  EXPECT_EQ(a->opt.integrator, b->opt.integrator);
  EXPECT_EQ(a->opt.cone, b->opt.cone);
  EXPECT_EQ(a->opt.jacobian, b->opt.jacobian);
  EXPECT_EQ(a->opt.solver, b->opt.solver);
  EXPECT_EQ(a->opt.iterations, b->opt.iterations);
  EXPECT_EQ(a->opt.noslip_iterations, b->opt.noslip_iterations);
  EXPECT_NEAR(a->opt.tolerance, b->opt.tolerance, kParameterTolerance);
  EXPECT_NEAR(a->opt.impratio, b->opt.impratio, kParameterTolerance);
  EXPECT_NEAR(a->opt.density, b->opt.density, kParameterTolerance);
  EXPECT_NEAR(a->opt.viscosity, b->opt.viscosity, kParameterTolerance);
  expectNear("opt.gravity", a->opt.gravity, b->opt.gravity, 3);
  expectNear("opt.wind", a->opt.wind, b->opt.wind, 3);
  expectNear("opt.magnetic", a->opt.magnetic, b->opt.magnetic, 3);
  EXPECT_EQ(a->opt.disableflags, b->opt.disableflags);
  EXPECT_EQ(a->opt.enableflags, b->opt.enableflags);

  // Bodies: tree, frames, masses, inertias.
  expectSameNames(mjOBJ_BODY, a->nbody, a, b);
  expectEqual("body_parentid", a->body_parentid, b->body_parentid, a->nbody);
  expectNear("body_pos", a->body_pos, b->body_pos, 3 * a->nbody);
  expectSameRotation("body_quat", a->body_quat, b->body_quat, a->nbody);
  expectNear("body_ipos", a->body_ipos, b->body_ipos, 3 * a->nbody);
  expectSameRotation("body_iquat", a->body_iquat, b->body_iquat, a->nbody);
  expectNear("body_mass", a->body_mass, b->body_mass, a->nbody);
  expectNear("body_inertia", a->body_inertia, b->body_inertia, 3 * a->nbody);

  // Joints and degrees of freedom.
  expectSameNames(mjOBJ_JOINT, a->njnt, a, b);
  expectEqual("jnt_type", a->jnt_type, b->jnt_type, a->njnt);
  expectEqual("jnt_bodyid", a->jnt_bodyid, b->jnt_bodyid, a->njnt);
  expectEqual("jnt_limited", a->jnt_limited, b->jnt_limited, a->njnt);
  expectNear("jnt_pos", a->jnt_pos, b->jnt_pos, 3 * a->njnt);
  expectNear("jnt_axis", a->jnt_axis, b->jnt_axis, 3 * a->njnt);
  expectNear("jnt_stiffness", a->jnt_stiffness, b->jnt_stiffness, a->njnt);
  expectNear("jnt_margin", a->jnt_margin, b->jnt_margin, a->njnt);
  expectNear("jnt_solref", a->jnt_solref, b->jnt_solref, mjNREF * a->njnt);
  expectNear("jnt_solimp", a->jnt_solimp, b->jnt_solimp, mjNIMP * a->njnt);
  for (int j = 0; j < a->njnt; ++j) {
    // Ranges matter only where the joint is limited.
    if (a->jnt_limited[j]) expectNear("jnt_range", a->jnt_range + 2 * j, b->jnt_range + 2 * j, 2);
  }
  expectNear("qpos0", a->qpos0, b->qpos0, a->nq);
  expectNear("qpos_spring", a->qpos_spring, b->qpos_spring, a->nq);
  expectNear("dof_armature", a->dof_armature, b->dof_armature, a->nv);
  expectNear("dof_damping", a->dof_damping, b->dof_damping, a->nv);
  expectNear("dof_frictionloss", a->dof_frictionloss, b->dof_frictionloss, a->nv);

  // Geoms: shape, placement, contact parameters.
  expectEqual("geom_type", a->geom_type, b->geom_type, a->ngeom);
  expectEqual("geom_bodyid", a->geom_bodyid, b->geom_bodyid, a->ngeom);
  expectEqual("geom_contype", a->geom_contype, b->geom_contype, a->ngeom);
  expectEqual("geom_conaffinity", a->geom_conaffinity, b->geom_conaffinity, a->ngeom);
  expectEqual("geom_condim", a->geom_condim, b->geom_condim, a->ngeom);
  expectEqual("geom_priority", a->geom_priority, b->geom_priority, a->ngeom);
  expectNear("geom_size", a->geom_size, b->geom_size, 3 * a->ngeom);
  expectNear("geom_pos", a->geom_pos, b->geom_pos, 3 * a->ngeom);
  expectSameRotation("geom_quat", a->geom_quat, b->geom_quat, a->ngeom);
  expectNear("geom_friction", a->geom_friction, b->geom_friction, 3 * a->ngeom);
  expectNear("geom_solmix", a->geom_solmix, b->geom_solmix, a->ngeom);
  expectNear("geom_solref", a->geom_solref, b->geom_solref, mjNREF * a->ngeom);
  expectNear("geom_solimp", a->geom_solimp, b->geom_solimp, mjNIMP * a->ngeom);
  expectNear("geom_margin", a->geom_margin, b->geom_margin, a->ngeom);
  expectNear("geom_gap", a->geom_gap, b->geom_gap, a->ngeom);

  // Actuators: transmission, gains, gears, ranges (names differ: the reference has none).
  expectEqual("actuator_trntype", a->actuator_trntype, b->actuator_trntype, a->nu);
  expectEqual("actuator_trnid", a->actuator_trnid, b->actuator_trnid, 2 * a->nu);
  expectEqual("actuator_dyntype", a->actuator_dyntype, b->actuator_dyntype, a->nu);
  expectEqual("actuator_gaintype", a->actuator_gaintype, b->actuator_gaintype, a->nu);
  expectEqual("actuator_biastype", a->actuator_biastype, b->actuator_biastype, a->nu);
  expectNear("actuator_gear", a->actuator_gear, b->actuator_gear, 6 * a->nu);
  expectNear("actuator_gainprm", a->actuator_gainprm, b->actuator_gainprm, mjNGAIN * a->nu);
  expectNear("actuator_biasprm", a->actuator_biasprm, b->actuator_biasprm, mjNBIAS * a->nu);
  expectNear("actuator_dynprm", a->actuator_dynprm, b->actuator_dynprm, mjNDYN * a->nu);
  expectEqual("actuator_ctrllimited", a->actuator_ctrllimited, b->actuator_ctrllimited, a->nu);
  expectNear("actuator_ctrlrange", a->actuator_ctrlrange, b->actuator_ctrlrange, 2 * a->nu);
  expectEqual("actuator_forcelimited", a->actuator_forcelimited, b->actuator_forcelimited, a->nu);
  for (int u = 0; u < a->nu; ++u) {
    if (a->actuator_forcelimited[u]) {
      expectNear("actuator_forcerange", a->actuator_forcerange + 2 * u, b->actuator_forcerange + 2 * u, 2);
    }
  }
}

class ReferenceModel : public ::testing::TestWithParam<Benchmark> {};

TEST_P(ReferenceModel, CompiledModelsAgree) {
  const Benchmark benchmark = GetParam();
  if (!referenceAvailable(benchmark)) {
    GTEST_SKIP() << "reference model " << referencePath(benchmark)
                 << " is absent; skipping the " << benchmark.task << " comparison";
  }
  const ModelPtr ours = load(std::string(TRPO_SOURCE_DIR) + "/" + benchmark.model);
  const ModelPtr reference = load(referencePath(benchmark));
  ASSERT_TRUE(ours && reference);
  compareModels(ours.get(), reference.get());
}

TEST_P(ReferenceModel, SameControlsGiveSameTrajectory) {
  const Benchmark benchmark = GetParam();
  const std::string robot = benchmark.task;
  if (!referenceAvailable(benchmark)) {
    GTEST_SKIP() << "reference model " << referencePath(benchmark)
                 << " is absent; skipping the " << benchmark.task << " comparison";
  }
  EnvironmentSettings settings;
  settings.task = benchmark.task;
  settings.seed = 3;
  Environment env(settings);  // reset with noise: a generic start state
  const ModelPtr reference = load(referencePath(benchmark));
  ASSERT_TRUE(reference);
  const DataPtr data(mj_makeData(reference.get()));
  // The whole state (the ant's free joint included), not only the 1-DOF joints.
  const mjtNum* qpos = env.data()->qpos;
  const mjtNum* qvel = env.data()->qvel;
  ASSERT_EQ(reference->nq, env.model()->nq);
  ASSERT_EQ(reference->nv, env.model()->nv);
  for (int i = 0; i < reference->nq; ++i) data->qpos[i] = qpos[i];
  for (int i = 0; i < reference->nv; ++i) data->qvel[i] = qvel[i];

  Rng rng(17);
  Eigen::VectorXd control(env.controlSize());
  double largest_difference = 0.0;
  for (int step = 0; step < 100; ++step) {
    rng.fillUniform(-1.0, 1.0, control);
    env.stepControl(control);
    for (int u = 0; u < reference->nu; ++u) data->ctrl[u] = control[u];
    for (int k = 0; k < env.task().frame_skip; ++k) mj_step(reference.get(), data.get());
    for (int i = 0; i < reference->nq; ++i) {
      ASSERT_NEAR(qpos[i], data->qpos[i], kTrajectoryTolerance)
          << robot << " qpos[" << i << "] after " << step + 1 << " environment steps";
      largest_difference = std::max(largest_difference, std::abs(qpos[i] - data->qpos[i]));
    }
    for (int i = 0; i < reference->nv; ++i) {
      ASSERT_NEAR(qvel[i], data->qvel[i], kTrajectoryTolerance)
          << robot << " qvel[" << i << "] after " << step + 1 << " environment steps";
      largest_difference = std::max(largest_difference, std::abs(qvel[i] - data->qvel[i]));
    }
  }
  RecordProperty("largest_difference", std::to_string(largest_difference));
  std::cout << robot << ": largest |difference| over 100 steps " << largest_difference << "\n";
}

INSTANTIATE_TEST_SUITE_P(Robots, ReferenceModel,
                         ::testing::Values(Benchmark{"hopper", "urdf/hopper.xml", "hopper.xml"},
                                           Benchmark{"walker2d", "urdf/walker2d.xml", "walker2d.xml"},
                                           Benchmark{"swimmer", "urdf/swimmer.xml", "swimmer.xml"},
                                           Benchmark{"ant_v4", "robots/ant/ant.xml", "ant.xml"}),
                         [](const ::testing::TestParamInfo<Benchmark>& info) {
                           return std::string(info.param.task);
                         });

}  // namespace
}  // namespace trpo_ros

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
