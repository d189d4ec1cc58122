#!/usr/bin/env python3
"""Markdown table of a run's summary.json against the paper's numbers (SPEC.md) and
the reproduction targets. Usage: paper_table.py RUN_DIR/summary.json"""
import json
import sys

# quantity, path in summary.json (or a tuple of paths: the first present), paper value,
# allowed deviation (None: no target)
ROWS = [
    ("void ratio after isotropic compression", ("iso", "e"), 0.20, 0.01),
    ("coordination after isotropic compression", ("iso", "z"), 4.2, 0.15),
    ("peak axial strain (%)", ("peak", "eps11"), 0.8, 0.5),
    ("peak q/sigma0", ("peak", "q_over_s0"), None, None),
    ("residual onset eps11 (%)", ("residual", "onset_eps11"), 4.0, None),
    ("residual q/sigma0", ("residual", "q_over_s0"), None, None),
    ("void ratio at eps11 = 8 %", ("final", "e"), 0.23, 0.015),
    ("coordination at eps11 = 8 %", ("final", "z"), 3.5, 0.25),
    ("band angle to the horizontal (deg)", ("bands", "angle_deg"), 40, None),
    ("band width (<d>)", ("bands", "width_d"), None, None),
    # The loading stage's own value (stages.biaxial.control.s22_error_max); the run's
    # control.stress_error_max (every stress-controlled component of every stage driven at a
    # rate) is the same number when the loading is the only such stage, as in the paper scene.
    ("lateral stress error during loading, max abs(s22 - 1)",
     (("stages", "biaxial", "control", "s22_error_max"), ("control", "stress_error_max")), None, 0.01),
]
PERCENT = {("peak", "eps11"), ("residual", "onset_eps11")}


def get(s, path):
    if isinstance(path[0], tuple):
        return next((v for v in (get(s, p) for p in path) if v is not None), None)
    for k in path:
        if not isinstance(s, dict) or k not in s:
            return None
        s = s[k]
    return s


def main():
    s = json.load(open(sys.argv[1]))
    print("| quantity | this run | paper | target | met |")
    print("| --- | --- | --- | --- | --- |")
    for name, path, paper, tol in ROWS:
        v = get(s, path)
        if v is None:
            continue
        if path in PERCENT:
            v = 100 * v
        ref = "" if paper is None else f"{paper:g}"
        if tol is None:
            target, met = "", ""
        elif paper is None:
            target, met = f"< {tol:g}", "yes" if abs(v) < tol else f"no (by {abs(v) - tol:.3g})"
        else:
            target = f"+/- {tol:g}"
            miss = abs(v - paper) - tol
            met = "yes" if miss <= 0 else f"no (by {miss:.3g})"
        print(f"| {name} | {v:.4g} | {ref} | {target} | {met} |")
    print(f"\n{s['particles']} particles, {s['steps']} steps, wall {s['wall_seconds']:.0f} s "
          f"({s['particle_steps_per_second']:.3g} particle-steps/s), {s['backend']} with {s['threads']} thread(s), {s['real']}.")


if __name__ == "__main__":
    main()
