#!/usr/bin/env python3
"""The vjoint / Pinocchio table of benches/pinocchio/run.sh (standard library only).

Reads the harness's timing output (`model NAME: ...` then `time KERNEL MEDIAN_NS FASTEST_NS`
lines) and criterion's JSON estimates written since `--since` (the same kernels of
benches/kernels.rs), and writes one Markdown table with ratios to `--out`; with
`--benchmarks FILE`, also between the `<!-- pinocchio:begin -->` / `<!-- pinocchio:end -->`
markers of FILE. With `--casadi VERSION`, the harness files also hold the CasADi-generated C's
lines (`time casadi:KERNEL ...`, from casadi_harness), shown as a column of their own.
"""

import argparse
import json
import os
import sys

# (row, Pinocchio kernel of the harness, criterion group of benches/kernels.rs)
ROWS = [
    ("mass matrix (Pinocchio: crba)", "crba", "mass_matrix", "generated"),
    ("Jacobian (computeJointJacobians + getJointJacobian, or getFrameJacobian at an offset)", "jacobian", "jacobian", "generated"),
    ("gravity (computeGeneralizedGravity)", "gravity", "gravity", "generated"),
    ("inverse dynamics (rnea)", "rnea", "inverse_dynamics", "generated"),
    ("forward dynamics (aba)", "aba", "forward_dynamics", "generated"),
    ("M^-1 (computeMinverse)", "computeMinverse", "mass_matrix_inverse", "generated"),
    ("OSC step (Pinocchio: FK + computeAllTerms + computeMinverse + LLT; vjoint: PlainOsc on the generated step)", "osc_step", "step_plain_osc", "generated_step"),
]
BEGIN, END = "<!-- pinocchio:begin -->", "<!-- pinocchio:end -->"


def harness_times(path):
    model, times = None, {}
    with open(path) as f:
        for line in f:
            w = line.split()
            if w[:1] == ["model"]:
                model = w[1].rstrip(":")
            elif w[:1] == ["time"] and len(w) == 4:
                times[w[1]] = (float(w[2]), float(w[3]))
    if model is None or not times:
        sys.exit(f"{path}: error: no harness timings in it")
    return model, times


def criterion_medians(root, since):
    """(group, function) -> (median ns, fastest sample ns), estimates written since `since`."""
    out = {}
    for dirpath, _dirs, files in os.walk(root):
        if os.path.basename(dirpath) != "new" or "estimates.json" not in files:
            continue
        est = os.path.join(dirpath, "estimates.json")
        if os.path.getmtime(est) < since:
            continue
        try:
            with open(os.path.join(dirpath, "benchmark.json")) as f:
                bm = json.load(f)
            with open(est) as f:
                median = json.load(f)["median"]["point_estimate"]
            fastest = float("nan")
            with open(os.path.join(dirpath, "sample.json")) as f:
                s = json.load(f)
                fastest = min(t / n for n, t in zip(s["iters"], s["times"]))
        except (OSError, KeyError, ValueError) as e:
            print(f"{dirpath}: skipped ({e})", file=sys.stderr)
            continue
        out[(bm["group_id"], bm["function_id"])] = (median, fastest)
    return out


def ns(x):
    if x != x:
        return "—"
    return f"{x:.0f} ns" if x >= 100 else f"{x:.1f} ns"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--criterion", required=True)
    ap.add_argument("--since", type=float, required=True)
    for k in ["date", "machine", "load-before", "load-after", "pinned", "rustc", "cxx", "out"]:
        ap.add_argument("--" + k, required=True)
    ap.add_argument("--benchmarks")
    ap.add_argument("--casadi", metavar="VERSION", help="CasADi's version: add the CasADi-generated C column")
    ap.add_argument("times", nargs="+")
    a = ap.parse_args()
    crit = criterion_medians(a.criterion, a.since)
    lines = [
        f"vjoint against Pinocchio 4.1.0 (PyPI `pin` wheel's headers, {a.cxx}, `-O3 -march=native`), "
        f"measured {a.date} on {a.machine}; rustc: {a.rustc}, release profile. Both sides pinned "
        f"to one core ({a.pinned}), run back to back by `benches/pinocchio/run.sh`; load average "
        f"(1, 5, 15 min) **{a.load_before}** before and **{a.load_after}** after. Median ns per "
        "call over the criterion bench's 1024 seeded configurations (one per call), fastest "
        "sample in brackets; every Pinocchio result checked equal to vjoint's (1e-9 relative) "
        "before timing.",
        "",
    ]
    if a.casadi:
        lines[0] += (
            f" CasADi C: Pinocchio's algorithms on `casadi::SX` (CasADi {a.casadi}, PyPI `casadi` wheel), "
            "written out by `casadi::CodeGenerator` (benches/pinocchio/casadi_codegen.cpp), compiled with "
            f"`gcc -O3 -march=native` and timed the same way (casadi_harness.cpp), checked equal to "
            "vjoint's (1e-9 relative) first; it covers M, J, g and the inverse dynamics."
        )
    for path in a.times:
        model, times = harness_times(path)
        vj = any(g.startswith(f"{model}/") for g, _ in crit)
        if a.casadi:
            lines.append(f"| {model} | vjoint (generated) | Pinocchio | CasADi C | Pinocchio / vjoint | CasADi C / vjoint |")
            lines.append("| --- | ---: | ---: | ---: | ---: | ---: |")
        else:
            lines.append(f"| {model} | vjoint (generated) | Pinocchio | vjoint / Pinocchio | Pinocchio / vjoint |")
            lines.append("| --- | ---: | ---: | ---: | ---: |")
        for row, pk, group, entry in ROWS:
            p = times.get(pk)
            c = times.get("casadi:" + pk)
            v = crit.get((f"{model}/{group}", entry)) if vj else None
            pc = f"{ns(p[0])} ({ns(p[1])})" if p else "—"
            vc = f"{ns(v[0])} ({ns(v[1])})" if v else "—"
            r1 = f"{v[0] / p[0]:.2f}" if v and p else ""
            r2 = f"**{p[0] / v[0]:.1f}x**" if v and p else ""
            if a.casadi:
                cc = f"{ns(c[0])} ({ns(c[1])})" if c else "—"
                r3 = f"**{c[0] / v[0]:.2f}x**" if v and c else ""
                lines.append(f"| {row} | {vc} | {pc} | {cc} | {r2} | {r3} |")
            else:
                lines.append(f"| {row} | {vc} | {pc} | {r1} | {r2} |")
        lines.append("")
        if not vj:
            peers = "Pinocchio and CasADi C" if a.casadi else "Pinocchio"
            lines.append(f"({model}: no criterion results of its generated kernels in this run; {peers} only.)")
            lines.append("")
    text = "\n".join(lines)
    with open(a.out, "w") as f:
        f.write("# vjoint against Pinocchio\n\nWritten by `benches/pinocchio/run.sh`; see "
                "`benches/pinocchio/README.md`.\n\n" + text)
    print(text)
    if a.benchmarks:
        with open(a.benchmarks) as f:
            doc = f.read()
        i, j = doc.find(BEGIN), doc.find(END)
        if i < 0 or j < i:
            sys.exit(f"{a.benchmarks}: error: no {BEGIN} ... {END} markers")
        section = "## Against Pinocchio (`benches/pinocchio/run.sh`)\n\n" + text + "\n"
        doc = doc[: i + len(BEGIN)] + "\n" + section + doc[j:]
        with open(a.benchmarks, "w") as f:
            f.write(doc)
        print(f"(written into {a.benchmarks})")


if __name__ == "__main__":
    main()
