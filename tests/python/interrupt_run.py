"""Runs a slow analytic.linear study into DIR from Python (the Ctrl-C test's child): prints
'interrupted' and exits 130 when run() raises KeyboardInterrupt."""
import sys

import rdea
from support import linear_study

out, resume = sys.argv[1], "--resume" in sys.argv
doc = linear_study(samples=60, out=out, sampler="mc")
doc["model"]["cost_s"] = 0.05
doc["execution"] = {"samples_at_once": 1}
try:
    r = rdea.Study(doc).run(resume=resume, progress=None)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(130)
print("done", r.n_done)
