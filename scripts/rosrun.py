"""Helpers shared by ./trpo train and ./trpo deploy: argument checks, a private ROS
master per run, progress files, the learning-curve plot, evaluation episodes."""
import csv
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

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


def default_config(task):
    """Training parameters of a task: config/<task>.yaml, else the default command's
    config/hopper.yaml (a user's task file has no config of its own until they write one)."""
    own = CONFIG / f"{task}.yaml"
    return own if own.is_file() else CONFIG / "hopper.yaml"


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


def stop_on_signals():
    """SIGTERM and SIGHUP (a supervisor, a CI timeout, a closed terminal) stop a run the
    way Ctrl-C does: each raises Interrupted, so the run's `finally` blocks stop its ROS
    graph. The exit status is then 128 + the signal number."""
    def handler(signum, frame):
        raise Interrupted(signum)
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, handler)


def exit_status(interrupt):
    return 128 + getattr(interrupt, "signum", signal.SIGINT)


def descendants(pid):
    """Pids of every live descendant of `pid` (from /proc's parent links). roslaunch
    starts each node in a session of its own, so a process group does not reach them."""
    children = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        # Fields after the command name, which is in parentheses and may hold spaces.
        fields = stat[stat.rfind(")") + 2:].split()
        children.setdefault(int(fields[1]), []).append(int(entry))
    found, pending = [], [pid]
    while pending:
        for child in children.get(pending.pop(), []):
            found.append(child)
            pending.append(child)
    return found


def stop(process, timeout=10.0):
    """Stops a roslaunch and everything it started: SIGINT (roslaunch shuts its nodes
    down), then SIGKILL to roslaunch and to every process it had started that is still
    alive, so nothing of the run is left behind."""
    if process is None:
        return
    # Ignored while stopping: a second signal must not cut the cleanup short.
    signals = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
    handlers = {sig: signal.signal(sig, signal.SIG_IGN) for sig in signals}
    try:
        tree = set(descendants(process.pid))
        if process.poll() is None:
            try:
                os.killpg(process.pid, signal.SIGINT)
                process.wait(timeout)
            except ProcessLookupError:
                pass
            except subprocess.TimeoutExpired:
                tree |= set(descendants(process.pid))
                try:
                    os.killpg(process.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                process.wait(5.0)
        for pid in tree:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
    finally:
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

    launch = subprocess.Popen(
        ["roslaunch", "trpo_ros", "deploy.launch", f"task:={task}", f"task_file:={task_file}",
         f"policy:={policy}", f"rviz:={'true' if rviz else 'false'}",
         f"realtime_factor:={realtime_factor}", f"seed:={seed}", *launch_args],
        env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    try:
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
    finally:
        stop(launch)
    return returns


def evaluate(task, policy, episodes, log_path, task_file=""):
    """Mean-action episodes of a trained policy, run through the simulator node. As fast
    as possible: deploy.launch runs in lockstep, so the returns do not depend on speed."""
    print(f"evaluating {pathlib.Path(policy).name} for {episodes} episodes in the simulator node ...",
          flush=True)
    with open(log_path, "w") as log:
        return deploy(task, policy, private_master_env(), log, episodes=episodes,
                      realtime_factor=0.0, task_file=task_file)
