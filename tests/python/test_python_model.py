"""A model written in Python under rdea's engine: statistics, fields, failures, threads, and a
10⁵-sample study killed with SIGKILL and resumed without loss."""
import os
import pathlib
import signal
import subprocess
import sys
import time
import unittest

import numpy as np

import rdea
from support import ROOT, same_bits, scratch

HERE = pathlib.Path(__file__).resolve().parent


def strength(x, fields, sample):
    """Hoek–Brown intact strength σ1 = σ3 + σci·sqrt(mi·σ3/σci + 1)."""
    s3, sci, mi = x["sigma3"], x["sigma_ci"], sample.params["mi"]
    return {"sigma1": s3 + sci * np.sqrt(mi * s3 / sci + 1.0)}


rdea.register_model("test.hoek_brown", strength, {"sigma1": "Pa"}, params={"mi": {"type": "number", "default": 10.0,
                                                                               "min": 1.0, "unit": "1"}})


def study(out, samples=2000, threads=1, extra=None):
    doc = {"name": "hb", "seed": 3, "sampler": {"type": "mc", "samples": samples},
           "parameters": {"sigma3": {"type": "uniform", "lower": 0.0, "upper": 20e6},
                          "sigma_ci": {"type": "normal", "mean": 100e6, "std": 10e6}},
           "model": {"type": "test.hoek_brown", "mi": 16.0},
           "execution": {"samples_at_once": threads}, "output": {"dir": str(out), "figures": False}}
    doc.update(extra or {})
    return doc


class PythonModel(unittest.TestCase):
    def test_outputs_follow_the_closed_form(self):
        r = rdea.Study(study(scratch("hb"))).run(progress=None)
        x = r.inputs
        expected = x["sigma3"] + x["sigma_ci"] * np.sqrt(16.0 * x["sigma3"] / x["sigma_ci"] + 1.0)
        self.assertEqual(r.n_done, 2000)
        np.testing.assert_array_equal(r.outputs["sigma1"], expected)  # the same arithmetic: bitwise
        self.assertEqual(r.units["sigma1"], "Pa")

    def test_its_params_are_checked_like_a_built_in_model(self):
        with self.assertRaises(rdea.StudyError) as caught:
            rdea.Study(study("out/unused", extra={"model": {"type": "test.hoek_brown", "mi": 0.5}}))
        self.assertIn("/model/mi", [p for p, _ in caught.exception.issues])
        with self.assertRaises(rdea.StudyError) as caught:
            rdea.Study(study("out/unused", extra={"model": {"type": "test.hoek_brow"}}))
        self.assertIn("did you mean 'test.hoek_brown'", str(caught.exception))

    def test_a_built_in_name_is_refused_and_registration_goes_on(self):
        with self.assertRaisesRegex(ValueError, "dem.ucs"):
            rdea.register_model("dem.ucs", strength, ["sigma1"])
        rdea.register_model("test.after_refusal", strength, ["sigma1"])
        self.assertIn("test.after_refusal", rdea.models)

    def test_two_threads_give_the_same_bits(self):
        one = rdea.Study(study(scratch("t1"), threads=1)).run(progress=None)
        two = rdea.Study(study(scratch("t2"), threads=2)).run(progress=None)
        self.assertTrue(same_bits(one.columns["sigma1"], two.columns["sigma1"]))

    def test_an_exception_fails_its_sample_only(self):
        def fragile(x, fields, sample):
            if sample.index % 10 == 3:
                raise ValueError(f"sample {sample.index} cracked")
            return {"y": x["a"] * 2}
        rdea.register_model("test.fragile", fragile, ["y"])
        doc = {"name": "f", "seed": 1, "sampler": {"type": "mc", "samples": 40},
               "parameters": {"a": {"type": "uniform", "lower": 0, "upper": 1}},
               "model": {"type": "test.fragile"}, "output": {"dir": str(scratch("fragile")), "figures": False}}
        r = rdea.Study(doc).run(progress=None)
        self.assertEqual(r.n_failed, 4)
        index, error = r.failures[0]
        self.assertEqual(index, 3)
        self.assertRegex(error, r"^ValueError: sample 3 cracked \(at .*test_python_model.py:\d+ in fragile\)$")
        np.testing.assert_array_equal(r.outputs["y"], r.inputs["a"] * 2)

        def wrong(x, fields, sample):
            return {"z": 1.0}
        rdea.register_model("test.fragile", wrong, ["y"])  # replaced
        r = rdea.Study(doc | {"output": {"dir": str(scratch("wrong")), "figures": False}}).run(progress=None)
        self.assertEqual(r.n_failed, 40)
        self.assertIn("'z', which is not a declared output", r.failures[0][1])

    def test_fields_and_series(self):
        points = np.array([[0.01 * i, 0.0, 0.0] for i in range(50)])

        def profile(x, fields, sample):
            f = fields["k"]
            return {"mean_k": float(f.mean()), "k": f}
        rdea.register_model("test.profile", profile, ["mean_k"], series=["k"], field_points=points)
        doc = {"name": "p", "seed": 5, "sampler": {"type": "mc", "samples": 8},
               "fields": {"k": {"kernel": {"type": "exponential", "theta": 0.1}, "generator": {"type": "cholesky"},
                                "marginal": {"type": "lognormal", "mean": 2.0, "cov": 0.2}}},
               "model": {"type": "test.profile"}, "output": {"dir": str(scratch("profile")), "figures": False}}
        r = rdea.Study(doc).run(progress=None)
        self.assertEqual(r.n_done, 8)
        for mean, curve in zip(r.outputs["mean_k"], r.series["k"]):
            self.assertEqual(len(curve), 50)
            self.assertTrue(same_bits(mean, curve.mean()))
            self.assertTrue(np.all(curve > 0))
        # one realization from Python equals the study's sample 2
        one = rdea.models["test.profile"].run(fields=doc["fields"], seed=5, index=2)
        self.assertTrue(same_bits(one["series"]["k"], r.series["k"][2]))


class KillAndResume(unittest.TestCase):
    def test_a_killed_study_of_100000_samples_resumes_without_loss(self):
        d = scratch("kill")
        script = [sys.executable, str(HERE / "python_model_run.py")]
        env = os.environ.copy()
        whole = subprocess.run(script + [str(d / "whole")], env=env, capture_output=True, text=True)
        self.assertEqual(whole.returncode, 0, whole.stderr)
        proc = subprocess.Popen(script + [str(d / "killed")], env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        journal = d / "killed" / "journal.jsonl"
        while proc.poll() is None:  # kill on observed progress, not after a sleep
            if journal.exists() and journal.stat().st_size > 2_000_000:
                proc.send_signal(signal.SIGKILL)
                break
            time.sleep(0.01)
        proc.wait()
        self.assertEqual(proc.returncode, -signal.SIGKILL, "the run finished before it was killed")
        resumed = subprocess.run(script + [str(d / "killed"), "--resume"], env=env, capture_output=True, text=True)
        self.assertEqual(resumed.returncode, 0, resumed.stderr)
        a, b = rdea.open(d / "whole"), rdea.open(d / "killed")
        self.assertEqual(a.n_done, 100_000)
        self.assertEqual(b.n_done, 100_000)
        self.assertTrue(same_bits(a.columns["sigma1"], b.columns["sigma1"]))
        self.assertEqual(a.statistics, b.statistics)
        self.assertGreater(b.evaluations.sum(), 0)


if __name__ == "__main__":
    unittest.main()
