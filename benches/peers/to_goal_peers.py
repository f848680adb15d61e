"""The project's solvers against CasADi's FATROP and IPOPT on the book's ToGoal unicycle.

Builds the same OCP in CasADi in multiple-shooting form (one RK4 step of 0.1 s per stage, stage
residuals (3 (p - g), 0.5 v, 0.5 w), terminal residuals 10 (p_N - g), the disc row
|p_k - c|^2 >= 0.09 at stages 0 ... N-1, 0 <= v <= 1, |w| <= 1.5), starts every solver cold from
the chapter's guess (u_k = (0.5, 0.2), states at x_0), and times the solve calls only. The
project's solvers are timed by the `to_goal_times` binary (built by this script with cargo);
the two drivers alternate for `--rounds` rounds and each figure is the median over all rounds.
Every time is printed as a multiple of PG-SQP's time for the same N in the same run.

Run (one core, as the README's table was measured):
    python3 -m venv .venv && .venv/bin/pip install -r benches/peers/requirements.txt
    taskset -c 1 .venv/bin/python benches/peers/to_goal_peers.py
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import time

import casadi as ca

ROOT = pathlib.Path(__file__).resolve().parents[2]
STEP = 0.1
GOAL = (2.0, 0.0)
CENTRE = (1.0, 0.05)
RADIUS = 0.3


def rk4_map():
    """x_{k+1} = RK4 step of (v cos th, v sin th, w) over STEP."""
    x = ca.SX.sym("x", 3)
    u = ca.SX.sym("u", 2)

    def f(s):
        return ca.vertcat(u[0] * ca.cos(s[2]), u[0] * ca.sin(s[2]), u[1])

    k1 = f(x)
    k2 = f(x + 0.5 * STEP * k1)
    k3 = f(x + 0.5 * STEP * k2)
    k4 = f(x + STEP * k3)
    return ca.Function("F", [x, u], [x + STEP / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)])


def build(horizon, solver):
    """The OCP in CasADi's Opti, variables and rows stage by stage as FATROP's structure
    detection wants them; returned as one function of the initial guesses."""
    step = rk4_map()
    opti = ca.Opti()
    x0 = opti.parameter(3)
    states, inputs = [opti.variable(3)], []
    cost = 0
    # FATROP's stage order: a stage's dynamics rows first, then its path rows (x_0 = p is one).
    for k in range(horizon):
        x = states[k]
        u = opti.variable(2)
        inputs.append(u)
        states.append(opti.variable(3))
        opti.subject_to(states[k + 1] == step(x, u))
        if k == 0:
            opti.subject_to(x == x0)
        r = ca.vertcat(3.0 * (x[0] - GOAL[0]), 3.0 * (x[1] - GOAL[1]), 0.5 * u[0], 0.5 * u[1])
        cost += 0.5 * ca.dot(r, r)
        opti.subject_to((x[0] - CENTRE[0]) ** 2 + (x[1] - CENTRE[1]) ** 2 >= RADIUS**2)
        opti.subject_to(opti.bounded(0.0, u[0], 1.0))
        opti.subject_to(opti.bounded(-1.5, u[1], 1.5))
    x = states[horizon]
    r = ca.vertcat(10.0 * (x[0] - GOAL[0]), 10.0 * (x[1] - GOAL[1]))
    cost += 0.5 * ca.dot(r, r)
    opti.minimize(cost)
    if solver == "fatrop":
        # Stage 0's rows: x_0 = p and the disc row; stages 1 ... N-1: the disc row (the input
        # bounds are rows too in Opti: two per stage).
        opti.solver("fatrop", {
            "expand": True,
            "structure_detection": "manual",
            "N": horizon,
            "nx": [3] * (horizon + 1),
            "nu": [2] * horizon + [0],
            "ng": [6] + [3] * (horizon - 1) + [0],
            "print_time": False,
            "fatrop": {"print_level": 0},
        })
    else:
        opti.solver("ipopt", {
            "expand": True,
            "print_time": False,
            "ipopt": {"print_level": 0, "sb": "yes", "bound_relax_factor": 0.0},
        })
    for k in range(horizon):
        opti.set_initial(inputs[k], [0.5, 0.2])
        opti.set_initial(states[k + 1], [0.0, 0.0, 0.0])
    opti.set_initial(states[0], [0.0, 0.0, 0.0])
    opti.set_value(x0, [0.0, 0.0, 0.0])
    return opti, x0


def time_peer(solver, horizon, solves):
    """Times the solver alone: Opti's problem as one CasADi function of x_0 (the initial guesses
    baked in), so that no Opti bookkeeping is timed; the outcome from one Opti solve."""
    opti, x0 = build(horizon, solver)
    solve = opti.to_function("solve", [x0], [opti.f])
    times = []
    for _ in range(solves):
        start = time.perf_counter()
        solve([0.0, 0.0, 0.0])
        times.append(time.perf_counter() - start)
    solution = opti.solve_limited()
    stats = solution.stats()
    status = "success" if stats.get("success") else str(stats.get("return_status", "failed"))
    return times, int(stats.get("iter_count", -1)), status, float(solution.value(opti.f))


def time_ours(binary, horizon, solves):
    output = subprocess.run(
        [str(binary), "--horizon", str(horizon), "--solves", str(solves)],
        check=True, capture_output=True, text=True,
    ).stdout
    return [json.loads(line) for line in output.splitlines() if line.strip()]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizons", type=int, nargs="+", default=[25, 50, 100])
    parser.add_argument("--solves", type=int, default=30)
    parser.add_argument("--rounds", type=int, default=3)
    options = parser.parse_args()
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "mpc-benches", "--bin", "to_goal_times"],
        check=True, cwd=ROOT,
    )
    binary = ROOT / "target" / "release" / "to_goal_times"
    rows = []
    for horizon in options.horizons:
        samples, outcome = {}, {}
        for _ in range(options.rounds):
            for line in time_ours(binary, horizon, options.solves):
                samples.setdefault(line["solver"], []).append(line["median_s"])
                outcome[line["solver"]] = (line["iterations"], line["status"], line["cost"])
            for peer in ("fatrop", "ipopt"):
                times, iterations, status, cost = time_peer(peer, horizon, options.solves)
                samples.setdefault(peer, []).extend(times)
                outcome[peer] = (iterations, status, cost)
        medians = {name: statistics.median(values) for name, values in samples.items()}
        rows.append((horizon, medians, outcome))
    names = ["pg-sqp", "multiple-shooting-sqp", "clarabel-sqp", "fatrop", "ipopt"]
    print("Cold from the chapter's guess; median solve time as a multiple of PG-SQP's (same N, same run)")
    print("| N | PG-SQP time | " + " | ".join(names[1:]) + " |")
    print("|---|---|" + "---|" * (len(names) - 1))
    for horizon, medians, _ in rows:
        base = medians["pg-sqp"]
        print(f"| {horizon} | {base * 1e3:.2f} ms | "
              + " | ".join(f"{medians[name] / base:.2f}" for name in names[1:]) + " |")
    print()
    for horizon, _, outcome in rows:
        for name in names:
            iterations, status, cost = outcome[name]
            print(f"N = {horizon:3d}  {name:22s} {status:24s} {iterations:4d} iterations  cost {cost:.6f}")


if __name__ == "__main__":
    main()
