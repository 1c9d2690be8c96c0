"""Compares usvt's linear sum assignment with scipy.optimize.linear_sum_assignment on tie-heavy random matrices.

Usage: lsap_vs_scipy.py <solver-executable> [count]
Exit 0 when every problem gives identical pairs (or the same error), 1 on any difference, 77 when scipy is absent.
The solver reproduces the tie-breaking of scipy >= 1.10 (the reference, bookworm's 1.10.1). An older scipy breaks
some ties differently (bullseye's 1.6.0: 32 of 5000 problems): there a different assignment of the same total cost
passes and is counted, a worse one or a different error still fails.
"""
import random
import subprocess
import sys

try:
    import numpy as np
    from scipy.optimize import linear_sum_assignment
except ImportError as exc:
    print(f"SKIP: numpy/scipy not importable by {sys.executable} ({exc})")
    sys.exit(77)


def random_matrix(rng):
    rows = rng.randint(0, 9) if rng.random() < 0.8 else rng.randint(10, 40)
    cols = rng.randint(0, 9) if rng.random() < 0.8 else rng.randint(10, 40)
    kind = rng.randrange(7)
    if kind == 0:  # small integers: many ties
        values = [float(rng.randint(0, 3)) for _ in range(rows * cols)]
    elif kind == 1:  # constant
        c = float(rng.randint(-2, 2))
        values = [c] * (rows * cols)
    elif kind == 2:  # IoU-like fractions, negated, with zeros
        values = [-(rng.randint(0, 6) / 7.0) if rng.random() < 0.6 else 0.0 for _ in range(rows * cols)]
    elif kind == 3:  # HOTA-like products of two fractions
        values = [-(rng.randint(0, 4) / 5.0) * (rng.randint(0, 3) / 9.0) for _ in range(rows * cols)]
    elif kind == 4:  # CLEAR-like: continuation bonus plus IoU, zeroed below a threshold
        values = []
        for _ in range(rows * cols):
            iou = rng.randint(0, 8) / 8.0
            score = (1000.0 if rng.random() < 0.3 else 0.0) + iou if iou >= 0.5 else 0.0
            values.append(-score)
    elif kind == 5:  # some +inf entries (may be infeasible)
        values = [float("inf") if rng.random() < 0.25 else float(rng.randint(0, 4)) for _ in range(rows * cols)]
    else:  # continuous values
        values = [rng.uniform(-1.0, 1.0) for _ in range(rows * cols)]
    if rng.random() < 0.01 and values:
        values[rng.randrange(len(values))] = float("nan") if rng.random() < 0.5 else float("-inf")
    maximize = rng.random() < 0.2
    return rows, cols, maximize, values


def scipy_answer(rows, cols, maximize, values):
    matrix = np.array(values, dtype=np.float64).reshape(rows, cols)
    try:
        r, c = linear_sum_assignment(matrix, maximize=maximize)
    except ValueError as exc:
        return "error infeasible" if "infeasible" in str(exc) else "error invalid"
    return " ".join(["ok"] + [f"{a} {b}" for a, b in zip(r.tolist(), c.tolist())])


def scipy_version():
    import scipy
    parts = []
    for piece in scipy.__version__.split(".")[:2]:
        digits = "".join(ch for ch in piece if ch.isdigit())
        parts.append(int(digits) if digits else 0)
    return tuple(parts)


def total(rows, cols, values, answer):
    """The cost of an "ok r c r c ..." answer, or None for an error answer."""
    words = answer.split()
    if not words or words[0] != "ok":
        return None
    pairs = list(map(int, words[1:]))
    return sum(values[pairs[i] * cols + pairs[i + 1]] for i in range(0, len(pairs), 2))


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    count = int(sys.argv[2]) if len(sys.argv) > 2 else 5000
    rng = random.Random(20261214)
    problems = [random_matrix(rng) for _ in range(count)]
    text = []
    for rows, cols, maximize, values in problems:
        text.append(f"{rows} {cols} {int(maximize)}")
        text.append(" ".join(repr(v) for v in values))
    run = subprocess.run([sys.argv[1]], input="\n".join(text) + "\n", capture_output=True, text=True, check=False)
    if run.returncode != 0:
        print(f"solver failed with exit code {run.returncode}: {run.stderr}")
        return 1
    ours = run.stdout.splitlines()
    if len(ours) != len(problems):
        print(f"solver answered {len(ours)} of {len(problems)} problems")
        return 1
    strict = scipy_version() >= (1, 10)
    mismatches = 0
    tie_breaks = 0
    for k, (problem, mine) in enumerate(zip(problems, ours)):
        expected = scipy_answer(*problem)
        if expected != mine.strip():
            rows, cols, _, values = problem
            theirs_cost = total(rows, cols, values, expected)
            ours_cost = total(rows, cols, values, mine.strip())
            if (not strict and theirs_cost is not None and ours_cost is not None and
                    len(expected.split()) == len(mine.split()) and
                    abs(theirs_cost - ours_cost) <= 1e-9 * max(1.0, abs(theirs_cost))):
                tie_breaks += 1
                continue
            mismatches += 1
            if mismatches <= 5:
                rows, cols, maximize, values = problem
                print(f"problem {k}: {rows}x{cols} maximize={maximize} values={values}")
                print(f"  scipy: {expected}\n  usvt:  {mine}")
    ties = sum(1 for p in problems if len(set(p[3])) < len(p[3]))
    print(f"{len(problems) - mismatches - tie_breaks} of {len(problems)} problems identical to scipy "
          f"({ties} with repeated values)")
    if tie_breaks:
        import scipy
        print(f"{tie_breaks} problems: another assignment of the same total cost (scipy {scipy.__version__} "
              f"breaks ties differently from the reference scipy >= 1.10)")
    return 1 if mismatches else 0


if __name__ == "__main__":
    sys.exit(main())
