#!/usr/bin/env python3
"""Reference values for gaitlab's statistics (src/results/stats.rs), from
scipy, rliable and statsmodels (arch's dependency) as installed from the package index. Reads a JSON file of
fixed inputs, prints a JSON object of results.

    python3 tests/stats/reference.py INPUTS.json
"""
import json
import sys

import numpy as np
import scipy.stats
from statsmodels.stats.proportion import confint_proportions_2indep
from rliable import library as rly
from rliable import metrics


def main():
    with open(sys.argv[1]) as f:
        cases = json.load(f)
    out = {"wilson": [], "iqm": [], "iqm_interval": [], "poi": [], "fisher": [], "permutation": [],
           "newcombe": []}
    for k, n in cases["proportions"]:
        ci = scipy.stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        out["wilson"].append([ci.low, ci.high])
    for x in cases["samples"]:
        x = np.asarray(x, dtype=float)
        out["iqm"].append(float(metrics.aggregate_iqm(x.reshape(-1, 1))))
        _, cis = rly.get_interval_estimates(
            {"a": x.reshape(-1, 1)}, lambda s: np.array([metrics.aggregate_iqm(s)]),
            reps=cases["reps"], random_state=np.random.RandomState(0))
        out["iqm_interval"].append([float(cis["a"][0][0]), float(cis["a"][1][0])])
    for x, y in cases["pairs"]:
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        out["poi"].append(float(metrics.probability_of_improvement(x.reshape(-1, 1), y.reshape(-1, 1))))
        res = scipy.stats.permutation_test(
            (x, y), lambda a, b: np.mean(a) - np.mean(b), permutation_type="independent",
            alternative="two-sided", n_resamples=np.inf)
        out["permutation"].append(float(res.pvalue))
    for a, n_a, b, n_b in cases["tables"]:
        out["fisher"].append(float(scipy.stats.fisher_exact([[a, n_a - a], [b, n_b - b]])[1]))
        low, high = confint_proportions_2indep(a, n_a, b, n_b, method="newcomb", compare="diff")
        out["newcombe"].append([float(low), float(high)])
    print(json.dumps(out))


if __name__ == "__main__":
    main()
