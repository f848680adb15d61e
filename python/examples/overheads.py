"""What crossing into Python costs, measured on this machine (nothing is asserted).

1. `Controller.step` called from Python against the Rust `PpfcController::step` inside it
   (`Controller.last_step_time`), on the default scenario's first cycles with an ideal plant:
   the difference is the bindings' per-call overhead (argument checks, the result object and
   its command array).
2. A Python-defined problem: the solve time per Python callback call, against the time of the
   same Python functions called in a plain Python loop (the callbacks' own cost).

    python python/examples/overheads.py [--cycles 2000]
"""

import argparse
import statistics
import time

import numpy as np

import ppfc_rs


def step_overhead(cycles):
    controller, _, _, q = ppfc_rs.Controller.from_scenario()
    calls, inside = [], []
    for _ in range(cycles):
        start = time.perf_counter_ns()
        result = controller.step(q, 0.8e-3)
        calls.append((time.perf_counter_ns() - start) / 1e3)
        inside.append(controller.last_step_time * 1e6)
        q = q + controller.dt * result.command
    overhead = [c - i for c, i in zip(calls, inside)]
    print(f"Controller.step over {cycles} cycles (µs): call mean {statistics.mean(calls):.2f}, "
          f"Rust step mean {statistics.mean(inside):.2f}, overhead mean "
          f"{statistics.mean(overhead):.2f}, median {statistics.median(overhead):.2f}")


def callback_cost(repeats):
    n = 20
    target = np.linspace(-1.0, 1.0, n)

    def cost(x):
        d = x - target
        return float(d @ d) + 0.1 * float(np.sum(x**4))

    def gradient(x):
        return 2 * (x - target) + 0.4 * x**3

    problem = ppfc_rs.Problem(n, cost, gradient, lower=[-0.5] * n, upper=[0.5] * n)
    per_call = []
    for _ in range(repeats):
        result = ppfc_rs.solve(problem, np.zeros(n), "pg-sqp")
        per_call.append(result.solve_time * 1e6 / result.callback_calls)
    x = np.zeros(n)
    loops = 20000
    start = time.perf_counter_ns()
    for _ in range(loops):
        cost(x)
        gradient(x)
    python_only = (time.perf_counter_ns() - start) / 1e3 / (2 * loops)
    print(f"Python problem (n = {n}, pg-sqp, {result.callback_calls} callback calls per solve): "
          f"solve time per callback call {statistics.median(per_call):.2f} µs, the same Python "
          f"functions in a plain loop {python_only:.2f} µs per call")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    step_overhead(args.cycles)
    callback_cost(args.repeats)


if __name__ == "__main__":
    main()
