"""The 95% Wilson score interval of a rate, shared by the scripts that print
rates from small splits (answer_gap.py, ablation_summary.py)."""
import math


def wilson_cell(p, n, z=1.96):
    """A rate p (0..1) over n > 0 trials as 'pct [lo, hi]', in percent."""
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return f"{100 * p:.1f} [{100 * (c - h):.1f}, {100 * (c + h):.1f}]"
