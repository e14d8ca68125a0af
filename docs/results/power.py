#!/usr/bin/env python3
"""Power of Fisher's exact test (two-sided, 0.05) to tell a seed success rate
of 0.5 from 0.05, by simulation; the figures REPRODUCTION.md quotes.

    python3 docs/results/power.py > docs/results/power.txt
"""
import numpy as np
from scipy.stats import fisher_exact

rng = np.random.default_rng(0)
draws = 6000
print("seeds_per_arm,power")
for n in (4, 8, 12, 14, 16, 17, 18, 20):
    hits = 0
    for _ in range(draws):
        a, b = rng.binomial(n, 0.5), rng.binomial(n, 0.05)
        hits += fisher_exact([[a, n - a], [b, n - b]])[1] < 0.05
    print(f"{n},{hits / draws:.3f}")
