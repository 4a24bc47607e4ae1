"""kappa_matches.py LENS_TXT TRUTH_TXT RTOL: every kappa lens-eval printed (LENS_TXT, lines
"x y alpha_x alpha_y kappa") is within RTOL of the true value on the same line of TRUTH_TXT
(one number a line); exits 1 naming the point otherwise."""
import sys

lens, truth_path, rtol = sys.argv[1], sys.argv[2], float(sys.argv[3])
truth = [float(v) for v in open(truth_path)]
rows = [list(map(float, line.split())) for line in open(lens) if not line.startswith("#")]
if len(rows) != len(truth):
    sys.exit(f"{lens}: {len(rows)} points; expected {len(truth)}")
for (x, y, ax, ay, kappa), want in zip(rows, truth):
    if not abs(kappa / want - 1) < rtol:
        sys.exit(f"{lens}: kappa {kappa} at ({x}, {y}); expected {want} within a relative {rtol}")
