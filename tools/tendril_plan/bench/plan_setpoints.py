#!/usr/bin/env python3
"""Writes a tendril-plan RESULT.json's knots as arm commands (JSON lines, the
form check_setpoints reads): every knot and STEPS straight-line steps in
configuration space between consecutive knots (phi by its shorter way).

usage: plan_setpoints.py RESULT.json OUT.jsonl [STEPS=16]
"""
import json
import math
import sys


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    steps = int(sys.argv[3]) if len(sys.argv) == 4 else 16
    knots = [k["sections"] for k in json.load(open(sys.argv[1]))["knots"]]
    n = 0
    with open(sys.argv[2], "w") as out:
        for i, knot in enumerate(knots):
            prev = knots[i - 1] if i > 0 else knot
            for s in range(1 if i > 0 else steps, steps + 1):
                u = s / steps
                sp = []
                for a, b in zip(prev, knot):
                    dphi = math.remainder(b["phi"] - a["phi"], 2 * math.pi)
                    phi = math.remainder(a["phi"] + u * dphi, 2 * math.pi)
                    sp.append({"length": a["length"] + u * (b["length"] - a["length"]),
                               "curvature": a["curvature"] + u * (b["curvature"] - a["curvature"]),
                               "phi": phi})
                out.write(json.dumps({"setpoint": sp}) + "\n")
                n += 1
    print(n, "setpoints")


if __name__ == "__main__":
    main()
