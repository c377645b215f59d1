"""Call overhead of the Python binding: one kernel call and one controller step timed from
Python, minus the same call timed inside Rust (Robot.time_in_rust, Controller.time_step_in_rust).
The overhead is what Python adds: argument checks and copies, the result array, the call itself.

    python python/examples/overhead.py   (medians of 7 repeats; the machine need not be quiet,
                                          but a busy one inflates both sides)
"""

import time

import numpy as np

import vjoint

CALLS = 20000
REPEATS = 7


def per_call(fn, calls=CALLS):
    start = time.perf_counter()
    for _ in range(calls):
        fn()
    return (time.perf_counter() - start) / calls


def median(xs):
    return float(np.median(xs))


def main():
    robot = vjoint.Robot(vjoint.shipped_spec("puma560"))
    q = np.array([0.1, -0.4, 0.3, 0.2, 0.8, -0.1])
    qd = np.zeros(6)
    target = robot.pose(q)
    rows = []
    for kernel in ["pose", "mass_matrix"]:
        fn = getattr(robot, kernel)
        py = median([per_call(lambda: fn(q)) for _ in range(REPEATS)])
        rust = median([robot.time_in_rust(kernel, q, CALLS) for _ in range(REPEATS)])
        rows.append((f"Robot.{kernel} (puma560, generated)", py, rust))
    for name in ["virtual-osc", "plain-osc"]:
        c = vjoint.Controller(robot, name)
        py = median([per_call(lambda: c.step(q, qd, target), CALLS // 4) for _ in range(REPEATS)])
        rust = median([c.time_step_in_rust(q, qd, target, CALLS // 4) for _ in range(REPEATS)])
        rows.append((f"Controller({name!r}).step", py, rust))
    print(f"{'call':<40} {'Python (us)':>12} {'Rust (us)':>10} {'overhead (us)':>14}")
    for label, py, rust in rows:
        print(f"{label:<40} {py * 1e6:>12.2f} {rust * 1e6:>10.2f} {(py - rust) * 1e6:>14.2f}")
    return rows


if __name__ == "__main__":
    main()
