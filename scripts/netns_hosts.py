"""Two hosts on one machine: network namespaces joined by a veth pair, for what crosses
machines (test/ros/multihost_test.py, `./trpo bench multihost`).

Host A and host B each have their loopback and one end of the pair, with addresses in a
private /30 that exists only inside them; nothing else is attached, so traffic goes only
between the two. A process on a host has that host's ROS_IP and the master on A.
Needs root (ip netns). remove() deletes both namespaces (and the pair with them); stop()
ends every process started here, in reverse order, SIGINT then SIGKILL.
"""
import os
import signal
import subprocess
import time

ADDR_A, ADDR_B = "10.213.77.1", "10.213.77.2"


def run(*args, check=True, timeout=60, **kwargs):
    return subprocess.run(list(args), check=check, timeout=timeout, capture_output=True,
                          text=True, **kwargs)


class TwoHosts:
    def __init__(self, tag, port):
        self.ns_a, self.ns_b = f"trpo_mh_a_{tag}", f"trpo_mh_b_{tag}"
        self.veth_a, self.veth_b = f"trpo{tag}a", f"trpo{tag}b"
        self.master = f"http://{ADDR_A}:{port}"
        self.processes = []

    def create(self):
        """@raises subprocess.CalledProcessError where namespaces cannot be made (no
        CAP_NET_ADMIN, a chroot): the caller decides whether that skips or fails."""
        for ns in (self.ns_a, self.ns_b):
            run("ip", "netns", "add", ns)
        run("ip", "link", "add", self.veth_a, "netns", self.ns_a, "type", "veth", "peer",
            "name", self.veth_b, "netns", self.ns_b)
        for ns, veth, address in ((self.ns_a, self.veth_a, ADDR_A),
                                  (self.ns_b, self.veth_b, ADDR_B)):
            run("ip", "-n", ns, "addr", "add", f"{address}/30", "dev", veth)
            run("ip", "-n", ns, "link", "set", veth, "up")
            run("ip", "-n", ns, "link", "set", "lo", "up")

    def remove(self):
        for ns in (self.ns_a, self.ns_b):  # deleting a namespace deletes its end of the pair
            run("ip", "netns", "del", ns, check=False)

    def env(self, address):
        """The environment of a process on host `address`: its own ROS_IP, A's master."""
        env = dict(os.environ)
        env.pop("ROS_HOSTNAME", None)  # it would win over ROS_IP
        env["ROS_IP"] = address
        env["ROS_MASTER_URI"] = self.master
        return env

    def start(self, ns, address, command, log):
        """A process on host `ns`, in a process group of its own (ours to stop); its
        output goes to the open file `log`."""
        process = subprocess.Popen(["ip", "netns", "exec", ns] + list(command),
                                   env=self.env(address), stdout=log,
                                   stderr=subprocess.STDOUT, process_group=0)
        self.processes.append(process)
        return process

    def on(self, ns, address, *command, timeout=60):
        """Runs `command` on host `ns` to its end; its CompletedProcess."""
        return run("ip", "netns", "exec", ns, *command, env=self.env(address), check=False,
                   timeout=timeout)

    def wait_for_master(self, seconds=30):
        """True once the master on A answers."""
        deadline = time.time() + seconds
        while self.on(self.ns_a, ADDR_A, "rosparam", "list", timeout=10).returncode != 0:
            if time.time() > deadline:
                return False
            time.sleep(0.3)
        return True

    def stop(self):
        for process in reversed(self.processes):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        deadline = time.time() + 10
        for process in self.processes:
            try:
                process.wait(max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        self.processes = []
