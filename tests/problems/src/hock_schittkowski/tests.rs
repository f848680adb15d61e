//! The transcription of every problem, checked against what the collection prints: the value at
//! the start, the optimum value at the published solution, feasibility, first-order optimality
//! (KKT with non-negative multipliers) and the analytic gradient.

use mpc_core::Problem;
use mpc_solvers::{check_gradient, GradientCheckOptions};

use super::{all, by_name, HsProblem};

const NAMES: [&str; 22] = [
    "HS1", "HS3", "HS4", "HS5", "HS21", "HS24", "HS28", "HS35", "HS36", "HS37", "HS38", "HS41",
    "HS44", "HS45", "HS48", "HS49", "HS50", "HS51", "HS52", "HS53", "HS76", "HS110",
];

fn cost(problem: &HsProblem, x: &[f64]) -> f64 {
    problem.cost(&mut (), x)
}

#[test]
fn the_collection_is_complete_and_consistent() {
    let problems = all();
    let names: Vec<&str> = problems.iter().map(HsProblem::name).collect();
    assert_eq!(names, NAMES);
    for problem in &problems {
        let m = problem.dimension();
        assert_eq!(problem.start().len(), m);
        assert_eq!(problem.constraints().dimension(), m);
        assert_eq!(problem.name(), format!("HS{}", problem.number()));
        assert!(problem.optimum_value().is_finite());
        assert_eq!(problem.optimum_point().map(<[f64]>::len), Some(m));
        assert_eq!(by_name(problem.name()).unwrap().number(), problem.number());
    }
    assert!(by_name("HS2").is_none());
}

/// `f(x⁰)` as printed in the collection.
#[test]
fn values_at_the_start_match_the_collection() {
    let printed = [
        ("HS1", 909.0),
        ("HS3", 1.00081),
        ("HS4", 3.323568),
        ("HS5", 1.0),
        ("HS21", -98.99),
        ("HS24", -0.01336459),
        ("HS28", 13.0),
        ("HS35", 2.25),
        ("HS36", -1000.0),
        ("HS37", -1000.0),
        ("HS38", 19192.0),
        ("HS41", -6.0),
        ("HS44", 0.0),
        ("HS45", 1.733333),
        ("HS48", 84.0),
        ("HS49", 266.0),
        ("HS50", 7516.0),
        ("HS51", 8.5),
        ("HS76", -1.25),
        ("HS110", -43.134337),
    ];
    for (name, value) in printed {
        let problem = by_name(name).unwrap();
        let f = cost(&problem, problem.start());
        assert!(
            (f - value).abs() <= 5e-7 * value.abs().max(1.0),
            "{name}: f(x0) = {f}, printed {value}"
        );
    }
}

#[test]
fn published_solutions_attain_the_published_values_and_are_feasible() {
    for problem in all() {
        let point = problem.optimum_point().unwrap();
        let f = cost(&problem, point);
        let expected = problem.optimum_value();
        assert!(
            (f - expected).abs() <= 1e-8 * expected.abs().max(1.0),
            "{}: f(x*) = {f}, published {expected}",
            problem.name()
        );
        let violation = problem.constraints().max_violation(point);
        assert!(
            violation <= 1e-12,
            "{}: violation {violation}",
            problem.name()
        );
    }
}

#[test]
fn published_solutions_are_kkt_points() {
    for problem in all() {
        let point = problem.optimum_point().unwrap();
        let residual = kkt_residual(&problem, point, 1e-9);
        assert!(
            residual <= 1e-7,
            "{}: KKT residual {residual}",
            problem.name()
        );
    }
}

#[test]
fn a_wrong_point_is_not_a_kkt_point() {
    let problem = by_name("HS35").unwrap();
    assert!(kkt_residual(&problem, &[1.0, 0.5, 0.5], 1e-9) > 1e-2);
    assert!(kkt_residual(&problem, problem.start(), 1e-9) > 1e-2);
}

#[test]
fn analytic_gradients_match_at_the_start_and_the_solution() {
    for problem in all() {
        for point in [problem.start(), problem.optimum_point().unwrap()] {
            let report =
                check_gradient(&problem, &mut (), point, &GradientCheckOptions::default()).unwrap();
            assert!(report.passed, "{}: {report}", problem.name());
        }
    }
}

#[test]
fn wrong_lengths_give_nan() {
    let problem = by_name("HS21").unwrap();
    assert!(cost(&problem, &[1.0]).is_nan());
    let mut gradient = [0.0; 3];
    assert!(problem
        .cost_gradient(&mut (), &[1.0, 2.0, 3.0], &mut gradient)
        .is_nan());
    assert!(gradient.iter().all(|g| g.is_nan()));
}

/// `‖∇f(x) − Σ λⱼ nⱼ‖∞ / max(1, ‖∇f‖∞)` for the best non-negative multipliers λ of the
/// constraints active at `x` (within `tolerance`), with `nⱼ` the gradient of active constraint
/// `cⱼ(x) ≥ 0`; an equality contributes `±` its row.
fn kkt_residual(problem: &HsProblem, x: &[f64], tolerance: f64) -> f64 {
    let m = problem.dimension();
    let mut gradient = vec![0.0; m];
    problem.cost_gradient(&mut (), x, &mut gradient);
    let constraints = problem.constraints();
    let mut normals: Vec<Vec<f64>> = Vec::new();
    let bounds = constraints.lower().iter().zip(constraints.upper());
    for (i, (xi, (lower, upper))) in x.iter().zip(bounds).enumerate() {
        let unit = |sign: f64| (0..m).map(|k| if k == i { sign } else { 0.0 }).collect();
        if (xi - lower).abs() <= tolerance {
            normals.push(unit(1.0));
        }
        if (xi - upper).abs() <= tolerance {
            normals.push(unit(-1.0));
        }
    }
    if let Some(linear) = constraints.linear() {
        for row in 0..linear.rows() {
            let a: Vec<f64> = (0..m).map(|k| linear.matrix().get(row, k)).collect();
            let value = linear.matrix().row_dot(row, x) + linear.offset()[row];
            if (value - linear.lower()[row]).abs() <= tolerance * value.abs().max(1.0) {
                normals.push(a.clone());
            }
            if (value - linear.upper()[row]).abs() <= tolerance * value.abs().max(1.0) {
                normals.push(a.iter().map(|v| -v).collect());
            }
        }
    }
    let multipliers = non_negative_least_squares(&normals, &gradient);
    let scale = gradient.iter().fold(1.0_f64, |s, g| s.max(g.abs()));
    (0..m)
        .map(|k| {
            let combination: f64 = normals
                .iter()
                .zip(&multipliers)
                .map(|(n, l)| n[k] * l)
                .sum();
            (gradient[k] - combination).abs()
        })
        .fold(0.0, f64::max)
        / scale
}

/// Lawson–Hanson: `min ‖Σⱼ λⱼ columnⱼ − b‖₂` over `λ ≥ 0`.
fn non_negative_least_squares(columns: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = columns.len();
    let mut lambda = vec![0.0; n];
    let mut passive = vec![false; n];
    let dual = |lambda: &[f64]| -> Vec<f64> {
        let residual: Vec<f64> = (0..b.len())
            .map(|k| b[k] - (0..n).map(|j| columns[j][k] * lambda[j]).sum::<f64>())
            .collect();
        columns
            .iter()
            .map(|c| c.iter().zip(&residual).map(|(a, r)| a * r).sum())
            .collect()
    };
    for _ in 0..10 * (n + 1) {
        let w = dual(&lambda);
        let entering = (0..n)
            .filter(|j| !passive[*j] && w[*j] > 1e-14)
            .max_by(|a, b| w[*a].total_cmp(&w[*b]));
        let Some(entering) = entering else { break };
        passive[entering] = true;
        loop {
            let z = least_squares_on(columns, b, &passive);
            if (0..n).all(|j| !passive[j] || z[j] > 0.0) {
                lambda = z;
                break;
            }
            let alpha = (0..n)
                .filter(|j| passive[*j] && z[*j] <= 0.0)
                .map(|j| lambda[j] / (lambda[j] - z[j]))
                .fold(f64::INFINITY, f64::min);
            for j in 0..n {
                lambda[j] += alpha * (z[j] - lambda[j]);
                if passive[j] && lambda[j] <= 1e-14 {
                    passive[j] = false;
                    lambda[j] = 0.0;
                }
            }
        }
    }
    lambda
}

/// Unconstrained least squares on the passive columns (normal equations, Gaussian elimination
/// with partial pivoting); zero for the others.
fn least_squares_on(columns: &[Vec<f64>], b: &[f64], passive: &[bool]) -> Vec<f64> {
    let index: Vec<usize> = (0..columns.len()).filter(|j| passive[*j]).collect();
    let p = index.len();
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
    let mut system: Vec<Vec<f64>> = index
        .iter()
        .map(|&i| {
            let mut row: Vec<f64> = index
                .iter()
                .map(|&j| dot(&columns[i], &columns[j]))
                .collect();
            row.push(dot(&columns[i], b));
            row
        })
        .collect();
    for col in 0..p {
        let pivot = (col..p)
            .max_by(|a, b| system[*a][col].abs().total_cmp(&system[*b][col].abs()))
            .unwrap();
        system.swap(col, pivot);
        let (upper, lower) = system.split_at_mut(col + 1);
        let pivot_row = &upper[col];
        for row in lower.iter_mut() {
            let factor = row[col] / pivot_row[col];
            for (entry, pivot_entry) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *entry -= factor * pivot_entry;
            }
        }
    }
    let mut solution = vec![0.0; p];
    for row in (0..p).rev() {
        let tail: f64 = (row + 1..p).map(|k| system[row][k] * solution[k]).sum();
        solution[row] = (system[row][p] - tail) / system[row][row];
    }
    let mut full = vec![0.0; columns.len()];
    for (k, &j) in index.iter().enumerate() {
        full[j] = solution[k];
    }
    full
}
