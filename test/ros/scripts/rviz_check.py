#!/usr/bin/python3
"""rviz under Xvfb loads the project's rviz config, shows the robot model and logs no
error; the screenshot is kept beside the test's result file (the workspace's
test_results folder under `./trpo test`).

Usage (from a .test file): rviz_check.py CONFIG ROBOT [rostest's arguments]
"""
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import matplotlib.image
import rostest

CONFIG = pathlib.Path(sys.argv[1])
ROBOT = sys.argv[2]
# Debian does not package media_export, which rviz asks rospack for (extra OGRE media
# paths); these two lines are printed at every start and are harmless.
KNOWN_LINES = ("[rospack] Error: no such package media_export",
               "[librospack]: error while executing command")
# The URDF's visual colour (urdf/<robot>.urdf material color0, rgba 0.8 0.6 0.4): lit
# surfaces keep r > g > b with a clear red-blue difference; the grey background, the
# grid and the TF axes do not.
MIN_ROBOT_PIXELS = 2000


def results_dir():
    for arg in sys.argv:
        if arg.startswith("--gtest_output=xml:"):
            return pathlib.Path(arg[len("--gtest_output=xml:"):]).parent
    return pathlib.Path.cwd()


def robot_pixels(png):
    image = matplotlib.image.imread(str(png))
    # ImageMagick writes a screen with no colour on it (rviz still starting) as a
    # greyscale PNG: one channel (or grey + alpha), so no robot pixels yet.
    if image.ndim < 3 or image.shape[2] < 3:
        return 0
    image = image[:, :, :3]
    height, width = image.shape[:2]
    # The 3D view: between the Displays dock (left) and the Views dock (right).
    view = image[int(0.1 * height):int(0.88 * height), int(0.3 * width):int(0.76 * width)]
    r, g, b = view[:, :, 0], view[:, :, 1], view[:, :, 2]
    return int(((r > g) & (g > b) & (r - b > 0.15) & (r > 0.25)).sum())


def stop(process, timeout=10.0):
    if process.poll() is not None:
        return
    process.send_signal(signal.SIGINT)
    try:
        process.wait(timeout)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


class RvizTest(unittest.TestCase):
    def test_rviz_shows_robot_model_without_errors(self):
        self.assertTrue(CONFIG.is_file(), f"no rviz config {CONFIG}")
        out = results_dir()
        out.mkdir(parents=True, exist_ok=True)
        screenshot = out / f"rviz_{ROBOT}.png"
        log_path = out / f"rviz_{ROBOT}.log"
        with tempfile.TemporaryDirectory(prefix="trpo_rviz_") as runtime:
            # Xvfb picks a free display and reports its number on the pipe.
            read_fd, write_fd = os.pipe()
            xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0",
                                     "1280x800x24", "-nolisten", "tcp"],
                                    pass_fds=(write_fd,), stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL)
            os.close(write_fd)
            rviz = None
            try:
                with os.fdopen(read_fd) as pipe:
                    display = ":" + pipe.readline().strip()
                self.assertNotEqual(display, ":", "Xvfb did not start")
                env = dict(os.environ, DISPLAY=display, XDG_RUNTIME_DIR=runtime)
                with open(log_path, "w") as log:
                    rviz = subprocess.Popen(["rviz", "-d", str(CONFIG)], env=env, stdout=log,
                                            stderr=subprocess.STDOUT)
                    pixels = 0
                    deadline = time.time() + 60
                    while time.time() < deadline and rviz.poll() is None:
                        time.sleep(2)
                        subprocess.run(["import", "-window", "root", str(screenshot)], env=env,
                                       check=True, timeout=30)
                        pixels = robot_pixels(screenshot)
                        if pixels >= MIN_ROBOT_PIXELS:
                            time.sleep(2)  # a last look after a few more frames
                            subprocess.run(["import", "-window", "root", str(screenshot)],
                                           env=env, check=True, timeout=30)
                            pixels = robot_pixels(screenshot)
                            break
                    alive = rviz.poll() is None
            finally:
                if rviz is not None:
                    stop(rviz)
                stop(xvfb)
        lines = log_path.read_text().splitlines()
        print(f"rviz: {pixels} robot pixels in the 3D view; screenshot {screenshot}; log {log_path}")
        self.assertTrue(alive, "rviz exited early:\n" + "\n".join(lines[-20:]))
        self.assertGreaterEqual(pixels, MIN_ROBOT_PIXELS,
                                f"the robot model is not in the 3D view (see {screenshot})")
        errors = [line for line in lines if line.strip() not in KNOWN_LINES and
                  any(word in line for word in ("ERROR", "Error", "error", "WARN"))]
        self.assertEqual(errors, [], "rviz logged errors")


if __name__ == "__main__":
    rostest.rosrun("trpo_ros", f"rviz_{ROBOT}", RvizTest, sys.argv)
