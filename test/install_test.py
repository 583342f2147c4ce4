#!/usr/bin/python3
"""The install space runs with the source tree out of the way (run by ./trpo test).

Usage: install_test.py SOURCE WORKSPACE RESULTS_DIR

Builds the install space of WORKSPACE (`catkin_make install`, on the build the tests
used) into a fresh temporary folder outside the source tree (DESTDIR) and, in a private mount
namespace where SOURCE (and the workspace inside it) is covered by an empty tmpfs,
with only the install space's setup.bash sourced:
  - rospack finds the package in the install space, messages load in Python and C++
    headers, libraries and the catkin CMake configuration are installed;
  - a downstream CMake project builds against the installed trpo_core headers and
    library through find_package(catkin COMPONENTS trpo_ros) (Eigen from DEPENDS);
  - the installed train.py trains cart-pole through train.launch (learner_node,
    rollout_node) and evaluates it through deploy.launch (simulator_node,
    policy_node), with the installed config/ and urdf/;
  - the installed trpo_experiment runs an iteration with the installed models.
Writes RESULTS_DIR/install_test.xml (JUnit), which scripts/test_summary.py counts.
Without root (no mount namespace) the checks run with the source tree in place and the
hiding check is reported as skipped.
"""
import os
import pathlib
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

PACKAGE = "trpo_ros"


def clean_env(home):
    """An environment with no workspace sourced: only Debian's ROS under /usr."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith("ROS") and k not in (
               "CMAKE_PREFIX_PATH", "PYTHONPATH", "LD_LIBRARY_PATH", "PKG_CONFIG_PATH",
               "CATKIN_SHELL", "_CATKIN_SETUP_DIR")}
    env["PATH"] = "/usr/bin:/bin:/usr/sbin:/sbin"
    env["ROS_HOSTNAME"] = "localhost"
    env["HOME"] = str(home)
    env["ROS_HOME"] = str(home / ".ros")
    env["ROS_LOG_DIR"] = str(home / "ros_log")
    return env


class Runner:
    """Runs bash command lines against the copied install space, the source hidden."""

    def __init__(self, source, install, home):
        self.source, self.install, self.home = source, install, home
        self.hidden = os.geteuid() == 0 and shutil.which("unshare") is not None

    def run(self, script, timeout=600):
        body = (f"set -e; source {shlex.quote(str(self.install))}/setup.bash; "
                f"cd {shlex.quote(str(self.home))}; {script}")
        if self.hidden:
            # A private mount namespace: the tmpfs over the source tree is seen by this
            # command only, and goes away with it.
            body = (f"mount -t tmpfs -o size=1m trpo_hidden {shlex.quote(str(self.source))} && "
                    f"test -z \"$(ls -A {shlex.quote(str(self.source))})\" && {body}")
            command = ["unshare", "--mount", "--propagation", "private", "bash", "-c", body]
        else:
            command = ["bash", "-c", body]
        try:
            done = subprocess.run(command, env=clean_env(self.home), capture_output=True,
                                  text=True, timeout=timeout)
        except subprocess.TimeoutExpired as err:
            return False, f"timed out after {timeout} s\n{err.stdout or ''}{err.stderr or ''}"
        return done.returncode == 0, done.stdout + done.stderr


DOWNSTREAM_CMAKE = """cmake_minimum_required(VERSION 3.10)
project(trpo_downstream)
set(CMAKE_CXX_STANDARD 17)
find_package(catkin REQUIRED COMPONENTS trpo_ros)
include_directories(${catkin_INCLUDE_DIRS})
add_executable(downstream main.cpp)
target_link_libraries(downstream ${catkin_LIBRARIES})
"""

DOWNSTREAM_MAIN = """#include <iostream>
#include "trpo_ros/core/mlp.h"
int main() {
  trpo_ros::MlpLayout layout;
  layout.input_size = 3;
  layout.hidden_sizes = {4};
  layout.output_size = 2;
  const trpo_ros::Mlp mlp(layout);
  Eigen::VectorXd theta;
  mlp.initialize(1, 1.0, &theta);
  Eigen::MatrixXd outputs;
  mlp.forward(theta, Eigen::MatrixXd::Ones(3, 5), &outputs);
  std::cout << "outputs " << outputs.rows() << " x " << outputs.cols() << std::endl;
  return outputs.rows() == 2 && outputs.cols() == 5 ? 0 : 1;
}
"""


def main():
    source, workspace, results = (pathlib.Path(a).resolve() for a in sys.argv[1:4])
    cases = []

    def case(name, ok, output, skipped=None):
        cases.append((name, ok, output, skipped))
        print(f"[install] {name}: {'skipped' if skipped else 'OK' if ok else 'FAILED'}",
              flush=True)

    start = time.time()
    temp = pathlib.Path(tempfile.mkdtemp(prefix="trpo_install_test_"))
    # DESTDIR: a fresh install tree each time, so a file an install rule no longer
    # installs cannot linger from an earlier `catkin_make install`.
    stage = temp / "stage"
    build = subprocess.run(
        ["catkin_make", "-C", str(workspace), "-DPYTHON_EXECUTABLE=/usr/bin/python3",
         "-DCMAKE_BUILD_TYPE=Release", f"-j{os.environ.get('TRPO_JOBS', '2')}", "install"],
        capture_output=True, text=True, env=dict(os.environ, DESTDIR=str(stage)))
    case("catkin_make_install", build.returncode == 0,
         (build.stdout + build.stderr)[-4000:])
    try:
        if build.returncode == 0:
            # Moved away from the prefix it was configured for: the install space
            # must not depend on where it was built.
            install = temp / "install"
            shutil.move(str(stage / str(workspace / "install").lstrip("/")), str(install))
            home = temp / "home"
            home.mkdir()
            runner = Runner(source, install, home)
            checks(runner, install, home, case)
    finally:
        shutil.rmtree(temp, ignore_errors=True)
    write_junit(results / "install_test.xml", cases, time.time() - start)
    return 0 if all(ok or skipped for _, ok, _, skipped in cases) else 1


def checks(runner, install, home, case):
    if runner.hidden:
        ok, out = runner.run(f"! test -e {shlex.quote(str(runner.source))}/package.xml")
        case("source_tree_hidden", ok, out)
    else:
        case("source_tree_hidden", True, "", skipped="needs root (unshare --mount) to hide "
             "the source tree; the checks ran with it in place")

    share = install / "share" / PACKAGE
    ok, out = runner.run(
        f"test \"$(rospack find {PACKAGE})\" = {shlex.quote(str(share))}; "
        f"for f in launch/train.launch launch/deploy.launch launch/sim.launch "
        f"launch/rollout_workers.launch config/cartpole.yaml config/hopper.rviz "
        f"urdf/hopper.xml urdf/hopper.urdf msg/TrainingStats.msg srv/Update.srv; do "
        f"test -f {shlex.quote(str(share))}/$f || {{ echo missing share/{PACKAGE}/$f; exit 1; }}; done; "
        f"for f in lib/libtrpo_core.so lib/libtrpo_sim.so lib/libtrpo_ros_nodes.so "
        f"include/trpo_ros/core/trpo.h include/trpo_ros/TrainingStats.h "
        f"share/{PACKAGE}/cmake/{PACKAGE}Config.cmake "
        f"lib/{PACKAGE}/simulator_node lib/{PACKAGE}/rollout_node lib/{PACKAGE}/learner_node "
        f"lib/{PACKAGE}/policy_node lib/{PACKAGE}/trpo_experiment lib/{PACKAGE}/train.py "
        f"lib/{PACKAGE}/deploy.py lib/{PACKAGE}/launch_process.py; do "
        f"test -e {shlex.quote(str(install))}/$f || {{ echo missing $f; exit 1; }}; done; "
        f"python3 -c 'from trpo_ros.msg import TrainingStats, PolicyParams; "
        f"from trpo_ros.srv import Update, Step; print(TrainingStats._type)'; "
        f"rosmsg show trpo_ros/TrainingStats | grep -q mean_return; echo files ok")
    case("installed_files", ok, out)

    downstream = home / "downstream"
    downstream.mkdir()
    (downstream / "CMakeLists.txt").write_text(DOWNSTREAM_CMAKE)
    (downstream / "main.cpp").write_text(DOWNSTREAM_MAIN)
    ok, out = runner.run(
        f"cd {shlex.quote(str(downstream))} && mkdir -p build && cd build && "
        f"cmake .. -DPYTHON_EXECUTABLE=/usr/bin/python3 > cmake.log 2>&1 || "
        f"{{ tail -30 cmake.log; exit 1; }}; make > make.log 2>&1 || {{ tail -30 make.log; exit 1; }}; "
        f"./downstream")
    case("downstream_build", ok, out)

    run_folder = home / "cartpole"
    ok, out = runner.run(
        f"rosrun {PACKAGE} train.py --task cartpole --iterations 2 --workers 1 --seed 3 "
        f"--output {shlex.quote(str(run_folder))} --eval-episodes 1", timeout=900)
    rows = []
    if (run_folder / "progress.csv").is_file():
        rows = (run_folder / "progress.csv").read_text().splitlines()[1:]
    ok = ok and "evaluation return:" in out and len(rows) == 2 and \
        (run_folder / "policy.trpo").is_file()
    if not ok and (run_folder / "train.log").is_file():
        out += "\n--- train.log ---\n" + (run_folder / "train.log").read_text()[-4000:]
    case("train_and_deploy_from_install", ok, out)

    ok, out = runner.run(
        f"rosrun {PACKAGE} trpo_experiment --task cartpole --algorithm single_path "
        f"--iterations 1 --eval-episodes 1 --seed 0 --output {shlex.quote(str(home / 'experiment'))}")
    ok = ok and (home / "experiment" / "progress.csv").is_file()
    case("trpo_experiment_from_install", ok, out)


def write_junit(path, cases, seconds):
    path.parent.mkdir(parents=True, exist_ok=True)
    failures = sum(1 for _, ok, _, skipped in cases if not ok and not skipped)
    suite = ET.Element("testsuite", name="install", tests=str(len(cases)),
                       failures=str(failures), time=f"{seconds:.1f}")
    for name, ok, output, skipped in cases:
        element = ET.SubElement(suite, "testcase", classname="install", name=name)
        if skipped:
            ET.SubElement(element, "skipped", message=skipped)
        elif not ok:
            failure = ET.SubElement(element, "failure", message=f"{name} failed")
            failure.text = output
        ET.SubElement(element, "system-out").text = output
    ET.ElementTree(suite).write(path, encoding="unicode")


if __name__ == "__main__":
    sys.exit(main())
