"""Helpers shared by ./trpo train and ./trpo deploy: argument checks, a private ROS
master per run, progress files, the learning-curve plot, evaluation episodes."""
import contextlib
import csv
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import psutil

ROOT = pathlib.Path(__file__).resolve().parent.parent


def package_folder():
    """The package's files: this source tree, or (installed, the scripts in
    lib/trpo_ros) the install space's share/trpo_ros."""
    if (ROOT / "package.xml").is_file():
        return ROOT
    import rospkg
    return pathlib.Path(rospkg.RosPack().get_path("trpo_ros"))


CONFIG = package_folder() / "config"
# Default parent of the output folders: runs/ of the clone, or of the current folder
# when the scripts run from an install space.
RUNS = ROOT / "runs" if (ROOT / "package.xml").is_file() else pathlib.Path.cwd() / "runs"


def fail(message):
    print(f"trpo: {message}", file=sys.stderr)
    sys.exit(2)


def known_tasks():
    """The built-in tasks: one task file each, config/tasks/<task>.yaml."""
    return sorted(p.stem for p in (CONFIG / "tasks").glob("*.yaml"))


def task_file_name(path):
    """The task name a task file declares (its `name:`, else the file's stem); fails with
    a clear message when the file cannot be read. The nodes check the rest."""
    import yaml
    path = pathlib.Path(path)
    if not path.is_file():
        fail(f"task file not found: {path}")
    try:
        content = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as err:
        fail(f"task file {path} is not valid YAML: {err}")
    if not isinstance(content, dict):
        fail(f"task file {path} must hold a mapping of keys (config/tasks.md)")
    return str(content.get("name", path.stem))


def default_config(task, task_file=""):
    """Training parameters of a task: training.yaml beside its task file (the robots/
    convention), else config/<task>.yaml, else config/hopper.yaml, saying so plainly (a
    user's robot then trains with the hopper's settings)."""
    if task_file:
        beside = pathlib.Path(task_file).resolve().parent / "training.yaml"
        if beside.is_file():
            return beside
    own = CONFIG / f"{task}.yaml"
    if own.is_file():
        return own
    where = f" beside {task_file}" if task_file else ""
    print(f"note: no training.yaml{where} and no config/{task}.yaml: training with the "
          f"hopper's settings, {CONFIG / 'hopper.yaml'} (write training.yaml next to the task "
          "file, or give --config)", file=sys.stderr, flush=True)
    return CONFIG / "hopper.yaml"


def check_writable(folder):
    folder = pathlib.Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".write_test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        fail(f"output folder {folder} is not writable: {err.strerror}")


def private_master_env():
    """The environment for a run with its own ROS master on a free loopback port, so
    that two runs (or a run and a user's roscore) never share a graph by accident."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ)
    env["ROS_MASTER_URI"] = f"http://localhost:{port}"
    env.setdefault("ROS_HOSTNAME", "localhost")
    return env


class Interrupted(KeyboardInterrupt):
    """SIGINT, SIGTERM or SIGHUP arrived; `signum` says which."""

    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def stop_on_signals():
    """SIGTERM and SIGHUP (a supervisor, a CI timeout, a closed terminal) stop a run the
    way Ctrl-C does: each raises Interrupted, so the run's Launch blocks stop its ROS
    graph. The exit status is then 128 + the signal number."""
    def handler(signum, frame):
        raise Interrupted(signum)
    for sig in SIGNALS:
        signal.signal(sig, handler)


def exit_status(interrupt):
    return 128 + getattr(interrupt, "signum", signal.SIGINT)


def descendants(pid):
    """Pids of every live descendant of `pid`."""
    try:
        return [child.pid for child in psutil.Process(pid).children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def handles(pid):
    """pidfds of every live descendant of `pid`. Each is opened after its process was
    listed and kept only if it is still that process (psutil compares start times), so
    a signal through it never reaches a process that took a pid over since."""
    fds = []
    try:
        children = psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return fds
    for child in children:
        try:
            fd = os.pidfd_open(child.pid)
        except OSError:  # exited
            continue
        if child.is_running():
            fds.append(fd)
        else:
            os.close(fd)
    return fds


@contextlib.contextmanager
def held_signals():
    """SIGINT, SIGTERM and SIGHUP arriving in the with-block are held, then delivered to
    the handlers in place before it when it ends: the block's steps are not cut apart."""
    held = []
    previous = {sig: signal.signal(sig, lambda signum, frame: held.append(signum))
                for sig in SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for signum in held:
            signal.raise_signal(signum)


class Launch:
    """`with Launch(command, **popen_args) as process:` runs `command` (a roslaunch) in a
    process group of its own and stops it (stop()) when the block is left, whichever
    way. A signal arriving while it starts is delivered once the process is known, so
    an interrupt cannot leave it running."""

    def __init__(self, command, **popen_args):
        self.command, self.popen_args, self.process = command, popen_args, None

    def __enter__(self):
        try:
            with held_signals():
                self.process = subprocess.Popen(self.command, process_group=0, **self.popen_args)
        except BaseException:
            stop(self.process)
            raise
        return self.process

    def __exit__(self, *exc):
        stop(self.process)


def stop(process, timeout=10.0):
    """Stops a process started by Launch and everything it started, and nothing else.

    SIGINT to its process group (roslaunch then stops its nodes, each in a process group
    of its own), then up to `timeout` s for it to exit. If it is still running then,
    SIGKILL to its group and to every process it had started, each through a pidfd.
    Once it has exited by itself nothing is signalled: it has stopped its nodes, and
    the pids it had may be other processes' now. Signals are ignored meanwhile, so a
    second Ctrl-C cannot cut the clean-up short."""
    if process is None:
        return
    handlers = {sig: signal.signal(sig, signal.SIG_IGN) for sig in SIGNALS}
    started = []
    try:
        # Until `process` is reaped (by poll or wait) its pid, which is also its group's
        # id, cannot be reused: signalling the group reaches only the launch.
        if process.poll() is not None:
            return
        started = handles(process.pid)
        try:
            os.killpg(process.pid, signal.SIGINT)
            process.wait(timeout)
        except subprocess.TimeoutExpired:
            started += handles(process.pid)  # and those started since
            os.killpg(process.pid, signal.SIGKILL)
            for fd in started:
                try:
                    signal.pidfd_send_signal(fd, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            process.wait()
    finally:
        for fd in started:
            os.close(fd)
        for sig, handler in handlers.items():
            signal.signal(sig, handler)


def read_csv(path):
    try:
        with open(path, newline="") as f:
            text = f.read()
    except FileNotFoundError:
        return []
    # Only complete lines: the learner may be writing the last one.
    lines = text.splitlines(keepends=True)
    if lines and not lines[-1].endswith("\n"):
        lines = lines[:-1]
    return list(csv.DictReader(lines))


def errors(log):
    """The error lines of a roslaunch log (the reason a node stopped), at most 10."""
    try:
        lines = pathlib.Path(log).read_text(errors="replace").splitlines()
    except OSError:
        return []
    return [l for l in lines if "[ERROR]" in l or "[FATAL]" in l][-10:]


def clock(seconds):
    seconds = int(seconds)
    return f"{seconds // 60:d}:{seconds % 60:02d}"


def policy_file(out):
    return pathlib.Path(out) / "policy.trpo"


def plot_curve(progress, png, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = read_csv(progress)
    steps = [float(r["env_steps"]) for r in rows]
    returns = [float(r["mean_return"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
    ax.plot(steps, returns)
    ax.set_xlabel("environment steps")
    ax.set_ylabel("mean episode return")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def policy_task(path):
    """The task name recorded in a policy file (docs/policy_file.md: magic, format
    version, policy version, then the task as a u32-length string), after checking the
    whole file's CRC-32, so a corrupted or truncated file stops a deploy at once (the
    controller checks everything else, and exits on a file it cannot use)."""
    import struct
    import zlib
    try:
        with open(path, "rb") as f:
            head = f.read()
    except OSError as err:
        fail(f"cannot read policy file {path}: {err.strerror}")
    if len(head) < 20 or head[:8] != b"TRPOPOLY":
        fail(f"{path} is not a trpo_ros policy file")
    (stored,) = struct.unpack_from("<I", head, len(head) - 4)
    if zlib.crc32(head[:-4]) != stored:
        fail(f"{path}: checksum mismatch (stored CRC-32 {stored}, computed "
             f"{zlib.crc32(head[:-4])}): the file is corrupted or truncated")
    (length,) = struct.unpack_from("<I", head, 16)
    if length > 4096 or len(head) < 20 + length:
        fail(f"{path}: truncated or malformed task name")
    return head[20:20 + length].decode("utf-8", "replace")


def deploy(task, policy, env, log, episodes=0, rviz=False, realtime_factor=1.0, seed=0,
           on_return=None, task_file="", launch_args=()):
    """Runs deploy.launch (simulator + policy node as its controller) and collects the
    episode returns the simulator publishes on /simulator/episode_return, until
    `episodes` of them (0: until the launch ends or Ctrl-C). Returns the list.
    launch_args: more NAME:=VALUE arguments of deploy.launch (the stand-in robot's)."""
    import rosgraph
    import rospy
    from std_msgs.msg import Float64

    returns = []

    def record(msg):
        if episodes and len(returns) >= episodes:
            return  # the simulator runs on until the launch is stopped: not asked for
        returns.append(msg.data)
        if on_return:
            on_return(len(returns), msg.data)

    with Launch(["roslaunch", "trpo_ros", "deploy.launch", f"task:={task}",
                 f"task_file:={task_file}", f"policy:={policy}",
                 f"rviz:={'true' if rviz else 'false'}", f"realtime_factor:={realtime_factor}",
                 f"seed:={seed}", *launch_args], env=env, stdout=log, stderr=subprocess.STDOUT) as launch:
        os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
        deadline = time.time() + 60
        while not rosgraph.is_master_online(env["ROS_MASTER_URI"]):
            if launch.poll() is not None or time.time() > deadline:
                fail(f"deploy.launch did not start; see {log.name}")
            time.sleep(0.2)
        rospy.init_node("trpo_deploy_monitor", anonymous=True, disable_signals=True)
        rospy.Subscriber("/simulator/episode_return", Float64, record)
        while episodes == 0 or len(returns) < episodes:
            if launch.poll() is not None:
                # Only a stop from outside ends a deploy: the controller exits (and the
                # launch with it) when it cannot use its policy file.
                fail(f"deploy.launch exited (status {launch.returncode}) after {len(returns)}"
                     f"{f' of {episodes}' if episodes else ''} episodes; see {log.name}")
            time.sleep(0.2)
    return returns


def evaluate(task, policy, episodes, log_path, task_file=""):
    """Mean-action episodes of a trained policy, run through the simulator node. As fast
    as possible: deploy.launch runs in lockstep, so the returns do not depend on speed."""
    print(f"evaluating {pathlib.Path(policy).name} for {episodes} episodes in the simulator node ...",
          flush=True)
    with open(log_path, "w") as log:
        return deploy(task, policy, private_master_env(), log, episodes=episodes,
                      realtime_factor=0.0, task_file=task_file)
