//! The benchmark report as a text table.

use std::fmt::Write;

use crate::bench::BenchReport;

/// One row per record: solves, converged solves, the solve time statistics (µs), the mean solve
/// time in units of one analytic cost + gradient evaluation at that horizon (`mean/eval`), mean
/// iterations, mean Algorithm 2 passes (inner solves), mean cost gap and largest violation; then
/// for real-time iterations one line with the feedback and preparation phases' times, also in
/// evaluations.
pub(crate) fn format(report: &BenchReport) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "PPFC OCP solve benchmark — {}", report.machine);
    let evaluations: Vec<String> = report
        .eval_time_us
        .iter()
        .map(|(hp, us)| format!("h_p {hp}: {us:.2} µs"))
        .collect();
    let _ = writeln!(
        out,
        "one analytic cost + gradient evaluation: {}",
        evaluations.join(", ")
    );
    let _ = writeln!(
        out,
        "{:<13} {:>3} {:<17} {:>6} {:>5} {:>10} {:>10} {:>10} {:>10} {:>9} {:>7} {:>6} {:>9} {:>9}",
        "solver",
        "h_p",
        "gradient",
        "solves",
        "conv",
        "mean µs",
        "p50 µs",
        "p99 µs",
        "max µs",
        "mean/eval",
        "iters",
        "passes",
        "cost gap",
        "max viol"
    );
    for r in &report.records {
        let per_eval = report
            .eval_time_us
            .get(&r.horizon)
            .map_or(f64::NAN, |eval| r.solve_time_us.mean / eval);
        let t = &r.solve_time_us;
        let _ = writeln!(
            out,
            "{:<13} {:>3} {:<17} {:>6} {:>5} {:>10.1} {:>10.1} {:>10.1} {:>10.1} {:>9.1} {:>7.2} {:>6.2} {:>9.1e} {:>9.1e}",
            r.solver.name(),
            r.horizon,
            r.gradient.name(),
            r.solves,
            r.converged,
            t.mean,
            t.p50,
            t.p99,
            t.max,
            per_eval,
            r.iterations_mean,
            r.passes_mean,
            r.cost_gap,
            r.max_violation
        );
    }
    for r in &report.records {
        let (Some(preparation), Some(eval)) =
            (r.preparation_time_us, report.eval_time_us.get(&r.horizon))
        else {
            continue;
        };
        let feedback = r.solve_time_us.mean;
        let _ = writeln!(
            out,
            "{} h_p {} ({}): feedback mean {feedback:.1} µs ({:.1} evals, p99 {:.1} µs), preparation mean {:.1} µs (p99 {:.1}), both {:.1} evals",
            r.solver.name(),
            r.horizon,
            r.gradient.name(),
            feedback / eval,
            r.solve_time_us.p99,
            preparation.mean,
            preparation.p99,
            (feedback + preparation.mean) / eval
        );
    }
    out
}
