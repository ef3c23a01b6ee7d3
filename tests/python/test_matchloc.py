"""The matchloc Python module: streaming equals batch, evaluation, matching, and bad input."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import matchloc

SHARED = os.environ.get("MATCHLOC_SHARED_DIR", "")
KITTI = os.path.join(SHARED, "data/kitti/sequences/07")


def require_shared(test, path):
    """Skips with one line where ../shared is absent; fails instead under MATCHLOC_REQUIRE_SHARED=1."""
    if os.path.exists(path):
        return
    if os.environ.get("MATCHLOC_REQUIRE_SHARED") == "1":
        test.fail(f"missing {path} (MATCHLOC_REQUIRE_SHARED=1)")
    test.skipTest(f"needs {path}")


def synthetic_sequence(root, frames, seed=4):
    out = os.path.join(root, "sequence")
    subprocess.run([os.environ["MATCHLOC_CLI"], "synth", "--out", out, "--seed", str(seed),
                    "--frames", str(frames)], check=True, capture_output=True)
    return out


def stamps_and_images(folder):
    """frames.csv's rows: name, timestamp."""
    rows = []
    with open(os.path.join(folder, "frames.csv")) as f:
        header = f.readline().strip().split(",")
        for line in f:
            values = dict(zip(header, line.strip().split(",")))
            rows.append((os.path.join(folder, "images", values["filename"]), float(values["timestamp"])))
    return rows


class StreamTest(unittest.TestCase):
    def test_frame_by_frame_equals_run(self):
        with tempfile.TemporaryDirectory() as root:
            sequence = synthetic_sequence(root, 8)
            batch = matchloc.run(sequence, os.path.join(root, "out"), static_mask=False)
            self.assertEqual(len(batch["trajectories"]), 1)
            self.assertIsNotNone(batch["metrics"])  # the synthetic sequence has ground truth
            odometry = matchloc.Odometry(os.path.join(sequence, "camera.json"))
            for image, stamp in stamps_and_images(sequence):
                pose = odometry.add(matchloc.read_gray(image), stamp)
                self.assertEqual(pose.shape, (4, 4))
                np.testing.assert_allclose(pose, odometry.poses[-1], atol=1e-12)
            streamed = odometry.finish()
            expected = batch["trajectories"][0]
            self.assertEqual(streamed["poses"].shape, expected["poses"].shape)
            np.testing.assert_allclose(streamed["poses"], expected["poses"], atol=1e-9)
            np.testing.assert_allclose(streamed["stamps"], expected["stamps"], atol=1e-9)
            self.assertEqual(len(streamed["pairs"]), 7)
            with self.assertRaises(ValueError):
                odometry.add(np.zeros((10, 10), np.uint8), 99.0)  # finished

    def test_the_bundle_adjustment_is_chosen_by_name(self):
        with tempfile.TemporaryDirectory() as root:
            sequence = synthetic_sequence(root, 4)
            out = os.path.join(root, "out")
            matchloc.run(sequence, out, static_mask=False, ba="off")
            with open(os.path.join(out, "config.json")) as f:
                self.assertEqual(json.load(f)["bundle"]["mode"], "off")
        with self.assertRaisesRegex(ValueError, "known: off, window, full"):
            matchloc.Odometry({"fx": 500, "fy": 500, "cx": 160, "cy": 120}, ba="all")

    def test_kitti_from_rgb_arrays(self):
        require_shared(self, os.path.join(KITTI, "image_0/000000.png"))
        images = sorted(os.listdir(os.path.join(KITTI, "image_0")))[:80:10]
        with open(os.path.join(KITTI, "times.txt")) as f:
            stamps = [float(line) for line in f]
        camera = {"fx": 707.0912, "fy": 707.0912, "cx": 601.8873, "cy": 183.1104}
        odometry = matchloc.Odometry(camera, speed=6.08)
        for name in images:
            gray = matchloc.read_gray(os.path.join(KITTI, "image_0", name))
            rgb = np.ascontiguousarray(np.repeat(gray[:, :, None], 3, axis=2))
            odometry.add(rgb, stamps[int(name[:6])])
        poses = odometry.finish()["poses"]
        truth = np.loadtxt(os.path.join(SHARED, "data/kitti/poses/07.txt"))
        truth = np.array([np.vstack([row.reshape(3, 4), [0, 0, 0, 1]])
                          for row in truth[[int(n[:6]) for n in images]]])
        metrics = matchloc.evaluate(truth, poses)
        # The C++ test's bound for the same kind of pairs (mean 0.0032 rad over KITTI 07 at 1 Hz).
        self.assertLess(metrics["challenge"]["rotation_rad"], 0.006)
        self.assertLess(metrics["challenge"]["translation_m"], 3.0)


class EvaluateTest(unittest.TestCase):
    def test_arrays_and_files(self):
        poses = np.tile(np.eye(4), (5, 1, 1))
        poses[:, 0, 3] = np.arange(5.0)
        same = matchloc.evaluate(poses, poses)
        self.assertAlmostEqual(same["challenge"]["rotation_rad"], 0.0, places=12)
        self.assertAlmostEqual(same["challenge"]["translation_m"], 0.0, places=12)
        shifted = poses.copy()
        shifted[:, 1, 3] = 0.5 * np.arange(5.0)  # each step 0.5 m off sideways
        offset = matchloc.evaluate(poses, shifted)["challenge"]["translation_m"]
        self.assertAlmostEqual(offset, 0.5, places=9)
        with tempfile.TemporaryDirectory() as root:
            sequence = synthetic_sequence(root, 5)
            out = os.path.join(root, "out")
            run = matchloc.run(sequence, out)
            files = matchloc.evaluate(os.path.join(out, "groundtruth.txt"),
                                      os.path.join(out, "trajectory.txt"))
            self.assertAlmostEqual(files["challenge"]["rotation_rad"],
                                   run["metrics"]["challenge"]["rotation_rad"], places=9)


class MatchTest(unittest.TestCase):
    def test_a_shifted_texture_matches_at_its_shift(self):
        rng = np.random.default_rng(3)
        texture = rng.integers(0, 255, (60, 80), dtype=np.uint8)
        big = np.kron(texture, np.ones((4, 4), np.uint8))  # 240 x 320, blocks of 4 pixels
        a, b = big[:, :300], np.ascontiguousarray(big[:, 12:312])  # b is a moved 12 px left
        result = matchloc.match(a, b, matcher="orb")
        n = len(result["confidence"])
        self.assertGreater(n, 50)
        self.assertEqual(result["points_a"].shape, (n, 2))
        shift = result["points_a"] - result["points_b"]
        close = np.abs(shift - [12, 0]).max(axis=1) < 1.5
        self.assertGreater(close.mean(), 0.9)


class BadInputTest(unittest.TestCase):
    def test_clear_value_errors(self):
        camera = {"fx": 500, "fy": 500, "cx": 160, "cy": 120}
        odometry = matchloc.Odometry(camera, matcher="orb")
        with self.assertRaisesRegex(ValueError, "dtype uint8"):
            odometry.add(np.zeros((240, 320), np.float32), 0.0)
        with self.assertRaisesRegex(ValueError, r"shape \(240, 320, 4\)"):
            odometry.add(np.zeros((240, 320, 4), np.uint8), 0.0)
        with self.assertRaisesRegex(ValueError, "contiguous"):
            odometry.add(np.zeros((240, 640), np.uint8)[:, ::2], 0.0)
        with self.assertRaisesRegex(ValueError, "fx"):
            matchloc.Odometry({"fx": 500})
        with self.assertRaisesRegex(ValueError, "unknown matcher|matcher"):
            matchloc.Odometry(camera, matcher="nope")
        with self.assertRaisesRegex(ValueError, "no-such-folder"):
            matchloc.run("/no-such-folder", tempfile.gettempdir())
        with self.assertRaisesRegex(ValueError, r"\(N, 4, 4\)"):
            matchloc.evaluate(np.zeros((3, 3)), np.zeros((3, 3)))
        with self.assertRaises(ValueError):
            odometry.finish()  # no frames


class StartTest(unittest.TestCase):
    def test_import_loads_no_image_codecs(self):
        """OpenCV's imgcodecs (GDAL and its 120 libraries) loads at the first image read, not at
        `import matchloc`: a user who evaluates trajectories or streams arrays never pays for it."""
        script = ("import matchloc, sys\n"
                  "def codecs():\n"
                  "    return 'libopencv_imgcodecs' in open('/proc/self/maps').read()\n"
                  "print(codecs())\n"
                  "print(matchloc.read_gray(sys.argv[1]).shape, codecs())\n")
        with tempfile.TemporaryDirectory() as root:
            image = os.path.join(root, "tiny.pgm")  # a 3 x 2 binary PGM, written without codecs
            with open(image, "wb") as f:
                f.write(b"P5\n3 2\n255\n" + bytes(range(6)))
            out = subprocess.run([sys.executable, "-c", script, image], check=True,
                                 capture_output=True, text=True).stdout.split("\n")
        self.assertEqual(out[:2], ["False", "(2, 3) True"])


if __name__ == "__main__":
    unittest.main()
