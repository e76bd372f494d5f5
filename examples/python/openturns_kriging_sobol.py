"""OpenTURNS on rdea's DEM: an rdea study wrapped as an OpenTURNS Function, a kriging metamodel of
the UCS over the bond strength c and tan φ fitted to DEM evaluations, checked on fresh ones, and
Sobol' indices computed by OpenTURNS on the metamodel.

    /usr/bin/python3 examples/python/openturns_kriging_sobol.py [--particles 300] [--train 12] [--test 6]

Needs python3-openturns. Each call of the function is a zip sweep of the study in
OUT/call_K (journaled: rerunning resumes nothing but skips nothing either — it is a new call).
"""
import argparse
import sys

import openturns as ot

import rdea
import rdea.openturns

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("--particles", type=int, default=300)
parser.add_argument("--train", type=int, default=12, help="DEM evaluations the kriging is fitted to")
parser.add_argument("--test", type=int, default=6, help="fresh DEM evaluations it is checked on")
parser.add_argument("--out", default="out/examples/openturns")
args = parser.parse_args()

# The uniform sample of traditional DEM (no field): one deterministic realization per point.
study = rdea.Study({
    "name": "ucs over c and tan phi",
    "seed": 1,
    "sampler": {"type": "mc", "samples": 1},
    "model": {"type": "dem.ucs", "particles": args.particles, "porosity": 0.45},
    "execution": {"samples_at_once": 0},
    "output": {"dir": args.out, "figures": False},
})
inputs = ["/model/bond_strength", "/model/tan_phi"]
ucs = rdea.openturns.function(study, inputs, ["ucs"], args.out)

distribution = ot.ComposedDistribution([ot.Uniform(8e6, 18e6), ot.Uniform(0.3, 1.0)])
distribution.setDescription(inputs)
ot.RandomGenerator.SetSeed(1)
x_train = ot.LHSExperiment(distribution, args.train, False, True).generate()
x_test = ot.LHSExperiment(distribution, args.test, False, True).generate()
y_train, y_test = ucs(x_train), ucs(x_test)

# Universal kriging with a linear trend: UCS grows about linearly with c.
basis = ot.LinearBasisFactory(2).build()
covariance = ot.MaternModel([5e6, 0.3], [2e6], 2.5)
kriging = ot.KrigingAlgorithm(x_train, y_train, covariance, basis)
kriging.run()
metamodel = kriging.getResult().getMetaModel()
q2 = ot.MetaModelValidation(x_test, y_test, metamodel).computePredictivityFactor()[0]

size = 2000
design = ot.SobolIndicesExperiment(distribution, size).generate()
sobol = ot.SaltelliSensitivityAlgorithm(design, metamodel(design), size)
first, total = sobol.getFirstOrderIndices(), sobol.getTotalOrderIndices()

print(f"DEM evaluations: {args.train} to fit, {args.test} to check ({args.particles} particles each)")
print(f"UCS at the training points: {y_train.getMin()[0] / 1e6:.2f} to {y_train.getMax()[0] / 1e6:.2f} MPa")
print(f"kriging Q2 on the fresh points: {q2:.3f}")
for j, name in enumerate(inputs):
    print(f"Sobol' {name}: first order {first[j]:.3f}, total {total[j]:.3f}")
sys.exit(0 if q2 > 0.8 else 1)
