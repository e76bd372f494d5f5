"""The Python examples (examples/python/) run, small, and say what they should."""
import os
import subprocess
import sys
import unittest

from support import ROOT, scratch

EXAMPLES = ROOT / "examples" / "python"


def run(name, *args):
    p = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], cwd=ROOT, env=os.environ.copy(),
                       capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


class Examples(unittest.TestCase):
    def test_openturns_kriging_and_sobol_on_the_dem(self):
        code, out = run("openturns_kriging_sobol.py", "--particles", 300, "--train", 10, "--test", 5,
                        "--out", scratch("openturns"))
        self.assertEqual(code, 0, out)
        self.assertIn("kriging Q2", out)
        self.assertIn("Sobol' /model/bond_strength", out)

    def test_morris_screening_of_the_dem(self):
        code, out = run("morris_screening.py", "--particles", 300, "--trajectories", 3, "--out", scratch("morris"))
        self.assertEqual(code, 0, out)
        self.assertIn("mu*", out)

    def test_paper_fig3_from_rdea_open(self):
        d = scratch("fig3")
        code, out = run("paper_fig3.py", d, "--particles", 300, "--porosity", 0.45, "--samples", 6)
        self.assertEqual(code, 0, out)
        self.assertTrue((d / "fig3_from_python.png").stat().st_size > 10_000)

    def test_a_python_model_under_the_engine(self):
        code, out = run("python_model.py", "--samples", 5000, "--out", scratch("python_model"))
        self.assertEqual(code, 0, out)
        self.assertIn("P(σ1 < 250 MPa)", out)


if __name__ == "__main__":
    unittest.main()
