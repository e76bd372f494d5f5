"""The Python API round trip: studies from Python give the CLI's results bitwise; errors carry the
JSON path; results, sweeps, components and single realizations."""
import json
import os
import signal
import subprocess
import sys
import time
import unittest

import numpy as np

import rdea
from support import ROOT, cli, linear_study, same_bits, scratch, small_ucs_study, write_study


class RoundTrip(unittest.TestCase):
    def check_same(self, python, cli_dir):
        c = rdea.open(cli_dir)
        self.assertEqual(sorted(python.outputs), sorted(c.outputs))
        for name in c.columns:
            self.assertTrue(same_bits(python.columns[name], c.columns[name]), name)
        for name, curves in c.series.items():
            for a, b in zip(python.series[name], curves):
                self.assertTrue(same_bits(a, b), name)
        self.assertEqual(python.statistics, c.statistics)

    def test_linear_study_equals_the_cli_bitwise(self):
        d = scratch("linear")
        doc = linear_study(out=d / "py")
        r = rdea.Study(doc).run(progress=None)
        self.assertEqual(r.n_done, 200)
        cli("run", write_study(linear_study(out=d / "cli"), d), "--progress", "none", "--no-figures")
        self.check_same(r, d / "cli")
        # the closed form: E[y] = 2 + 3·1 − 1.5·1
        self.assertAlmostEqual(r.outputs["y"].mean(), 3.5, delta=4 * r.statistics["y"]["std"] / np.sqrt(200))

    def test_a_dem_study_equals_the_cli_bitwise(self):
        d = scratch("ucs")
        r = rdea.Study(small_ucs_study(out=d / "py")).run(progress=None)
        self.assertEqual(r.n_done, 3)
        cli("run", write_study(small_ucs_study(out=d / "cli"), d), "--progress", "none", "--no-figures")
        self.check_same(r, d / "cli")
        self.assertGreater(r.outputs["ucs"].min(), 1e6)  # Pa: a rock-like strength, not a unit slip
        # one realization from Python, as sample 1 of the study
        doc = small_ucs_study()
        one = rdea.models["dem.ucs"].run(doc["model"] | {"type": "dem.ucs"}, fields=doc["fields"], seed=doc["seed"], index=1)
        self.assertTrue(same_bits(one["outputs"]["ucs"], r.columns["ucs"][1]))
        self.assertTrue(same_bits(one["series"]["stress"], r.series["stress"][1]))

    def test_resume_continues_a_study_started_from_python(self):
        d = scratch("resume")
        doc = linear_study(samples=50, out=d / "a", sampler="mc")  # mc: a count it extends to
        r = rdea.Study(doc).run(samples=20, progress=None)
        self.assertEqual(r.n_samples, 20)
        r = rdea.Study(doc).run(resume=True, progress=None)
        self.assertEqual(r.n_done, 50)
        whole = rdea.Study(linear_study(samples=50, out=d / "b", sampler="mc")).run(progress=None)
        self.assertTrue(same_bits(r.columns["y"], whole.columns["y"]))


class Calibrate(unittest.TestCase):
    def test_a_calibration_from_python_finds_the_closed_form(self):
        d = scratch("calibrate")
        doc = {
            "name": "linear_calibration", "seed": 5,
            "parameters": {"x1": {"type": "normal", "mean": 1.0, "std": 2.0}},
            "sampler": {"type": "mc", "samples": 200},
            "model": {"type": "analytic.linear", "intercept": 0.5, "coefficients": {"x1": 1.5}},
            "output": {"dir": str(d / "py"), "figures": False},
            "calibration": {"sample": "realizations", "stop": "point",
                            "parameters": [{"pointer": "/model/intercept", "lower": -10.0, "upper": 10.0}],
                            "targets": [{"output": "y", "value": 3.0, "tolerance": 1e-6}],
                            "method": {"xtol": 1e-12}, "max_evaluations": 200},
        }
        c = rdea.calibrate(doc, progress=None)
        self.assertIsInstance(c, rdea.CalibrationResults)
        # y = a + 1.5 x1 over the same 200 samples: a = 3 − 1.5 · mean(x1) exactly
        x1 = rdea.open(d / "py" / "eval_000").inputs["x1"]
        best = c.summary["best"]["parameters"]["/model/intercept"]
        self.assertAlmostEqual(best, 3.0 - 1.5 * x1.mean(), delta=1e-5)
        cli("calibrate", write_study(doc | {"output": {"dir": str(d / "cli"), "figures": False}}, d), "--progress",
            "none", "--no-figures")
        self.assertEqual(json.loads((d / "cli" / "calibration.json").read_text())["best"], c.summary["best"])


class Interrupt(unittest.TestCase):
    def test_ctrl_c_stops_writes_and_raises_keyboard_interrupt(self):
        d = scratch("interrupt")
        child = [sys.executable, str(ROOT / "tests/python/interrupt_run.py"), str(d / "run")]
        proc = subprocess.Popen(child, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, cwd=ROOT)
        journal = d / "run" / "journal.jsonl"
        while proc.poll() is None:  # interrupt on observed progress: 5 finished samples
            if journal.exists() and journal.read_text().count('"ok"') >= 5:
                proc.send_signal(signal.SIGINT)
                break
            time.sleep(0.01)
        out, _ = proc.communicate()
        self.assertEqual((proc.returncode, out.strip().splitlines()[-1]), (130, "interrupted"))
        r = rdea.open(d / "run")
        self.assertGreaterEqual(r.n_done, 5)
        self.assertLess(r.n_done, 60)
        self.assertFalse(r.complete)
        resumed = subprocess.run(child + ["--resume"], capture_output=True, text=True, cwd=ROOT)
        self.assertEqual(resumed.stdout.strip().splitlines()[-1], "done 60")
        whole = rdea.Study(linear_study(samples=60, out=d / "whole", sampler="mc")).run(progress=None)
        self.assertTrue(same_bits(rdea.open(d / "run").columns["y"], whole.columns["y"]))


class Errors(unittest.TestCase):
    def test_a_bad_key_names_its_json_path(self):
        doc = linear_study()
        doc["model"]["coefficents"] = doc["model"].pop("coefficients")
        with self.assertRaises(rdea.StudyError) as caught:
            rdea.Study(doc)
        paths = [p for p, _ in caught.exception.issues]
        self.assertIn("/model/coefficents", paths)
        self.assertIn("did you mean 'coefficients'", str(caught.exception))
        self.assertIsInstance(caught.exception, ValueError)

    def test_a_bad_value_and_a_bad_file(self):
        doc = linear_study()
        doc["sampler"]["samples"] = 0
        with self.assertRaises(rdea.StudyError) as caught:
            rdea.Study(doc)
        self.assertIn("/sampler/samples", [p for p, _ in caught.exception.issues])
        d = scratch("bad")
        (d / "dup.json").write_text('{"name": "a", "name": "b"}')
        with self.assertRaises(rdea.StudyError) as caught:
            rdea.load(d / "dup.json")
        self.assertIn("duplicate", str(caught.exception))
        with self.assertRaises(rdea.StudyError):
            rdea.Study(linear_study() | {"seed": float("nan")})

    def test_a_calibration_is_not_run_by_run(self):
        study = rdea.load(ROOT / "studies/calibration/paper.json")
        self.assertEqual(study.kind, "calibration")
        with self.assertRaisesRegex(ValueError, "rdea.calibrate"):
            study.run()


class Results(unittest.TestCase):
    def test_failures_series_and_frames(self):
        d = scratch("frames")
        doc = linear_study(samples=40, out=d)
        doc["model"]["fail_above"] = 5.0
        r = rdea.Study(doc).run(progress=None)
        y_all = r.columns["y"]
        self.assertEqual(r.n_done + r.n_failed, 40)
        self.assertGreater(r.n_failed, 0)
        self.assertTrue(np.all(r.outputs["y"] <= 5.0))
        self.assertTrue(np.all(np.isnan(y_all[r.status == 2])))
        self.assertIn("exceeds fail_above", r.failures[0][1])
        self.assertEqual(len(r.series["partial_sums"]), r.n_done)
        self.assertTrue(same_bits(r.series["partial_sums"][0][-1], r.outputs["y"][0]))
        frame = r.to_pandas()
        self.assertEqual(len(frame), r.n_done)
        self.assertTrue(same_bits(frame["y"].to_numpy(), r.outputs["y"]))
        self.assertEqual(len(r.to_pandas(all_samples=True)), 40)

    def test_a_sweep_opens_point_by_point(self):
        d = scratch("sweep")
        doc = linear_study(samples=10, out=d)
        doc["sweep"] = {"parameters": {"/model/intercept": [0.0, 10.0]}}
        r = rdea.Study(doc).run(progress=None)
        self.assertIsInstance(r, rdea.SweepResults)
        self.assertEqual(len(r), 2)
        np.testing.assert_allclose(r[1].outputs["y"] - r[0].outputs["y"], 10.0, rtol=0, atol=1e-12)
        frame = r.to_pandas()
        self.assertEqual(sorted(set(frame["/model/intercept"])), [0.0, 10.0])
        self.assertTrue(same_bits(r.outputs["y"], np.concatenate([r[0].outputs["y"], r[1].outputs["y"]])))
        self.assertEqual(r.point.tolist(), [0] * 10 + [1] * 10)

    def test_a_multifidelity_study_opens_with_its_levels(self):
        d = scratch("mf")
        study = rdea.load(ROOT / "studies/multifidelity_bar.json").with_values(
            {"/multifidelity/pilot_samples": 20, "/multifidelity/target/equivalent_samples": 200})
        r = study.run(out=d, progress=None, figures=False)
        self.assertIsInstance(r, rdea.MultifidelityResults)
        self.assertIn("level_0", r.runs)
        self.assertIsInstance(r.runs["level_0"], rdea.Results)
        self.assertTrue(r.allocation)

    def test_progress_callable_and_its_failure(self):
        d = scratch("progress")
        seen = []
        doc = linear_study(samples=30, out=d)
        doc["model"]["cost_s"] = 0.02
        doc["execution"] = {"samples_at_once": 1}
        rdea.Study(doc).run(progress=lambda done, failed, total: seen.append((done, total)))
        self.assertTrue(seen and all(t == 30 for _, t in seen))

        def stop(done, failed, total):
            if done >= 3:
                raise ValueError("enough")
        with self.assertRaisesRegex(ValueError, "enough"):
            rdea.Study(linear_study(samples=30, out=d / "stopped") | {"model": doc["model"]}).run(progress=stop)
        r = rdea.open(d / "stopped")
        self.assertLess(r.n_done, 30)
        self.assertGreaterEqual(r.n_done, 3)
        r = rdea.Study(linear_study(samples=30, out=d / "stopped") | {"model": doc["model"]}).run(resume=True, progress=None)
        self.assertEqual(r.n_done, 30)


class Components(unittest.TestCase):
    def test_list_and_describe(self):
        names = {c["name"] for c in rdea.components("model")}
        self.assertTrue({"dem.ucs", "dem.brazilian", "analytic.linear"} <= names)
        d = rdea.describe("dem.ucs")
        self.assertIn("particles", [p["key"] for p in d["params"]])
        self.assertIn("ucs", [o["name"] for o in d["outputs"]])
        self.assertIn("dem.ucs", d["text"])
        self.assertIn("ucs", rdea.models["dem.ucs"].outputs)
        with self.assertRaisesRegex(KeyError, "did you mean 'dem.ucs'"):
            rdea.describe("dem.usc")

    def test_validate_and_estimate(self):
        study = rdea.Study(linear_study(samples=100, out=scratch("estimate")))
        self.assertIn("100", study.validate())
        e = study.estimate()
        self.assertIsInstance(e, dict)

    def test_the_api_reference_is_current(self):
        generated = subprocess.run([sys.executable, str(ROOT / "scripts/python_api_docs.py")], capture_output=True,
                                   text=True, check=True).stdout
        self.assertEqual(generated, (ROOT / "docs/python-api.md").read_text(),
                         "regenerate: /usr/bin/python3 scripts/python_api_docs.py > docs/python-api.md")

    def test_a_path_given_to_study_is_loaded(self):
        self.assertEqual(rdea.Study(ROOT / "studies/quick.json").resolved, rdea.load(ROOT / "studies/quick.json").resolved)

    def test_with_values(self):
        s = rdea.Study(linear_study()).with_values({"/model/intercept": 5.0, "/sampler/samples": 12})
        self.assertEqual(s.resolved["model"]["intercept"], 5.0)
        self.assertEqual(s.resolved["sampler"]["samples"], 12)


if __name__ == "__main__":
    unittest.main()
