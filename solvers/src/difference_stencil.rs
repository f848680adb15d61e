//! Difference stencils for one coordinate, chosen so that no node leaves the bounds.
//!
//! A stencil approximates `∂f/∂µᵢ ≈ w₀ f(µ) + Σₖ wₖ f(µ + (pₖ − µᵢ) eᵢ)`. It is shared by the
//! [`crate::FiniteDifference`] wrapper and the derivative checkers, and applies unchanged to
//! vector functions (residuals, gradients).
//!
//! | formula              | nodes (offsets / h)   | error  |
//! |----------------------|-----------------------|--------|
//! | forward (backward)   | 0, ±1                 | O(h)   |
//! | central              | −1, +1                | O(h²)  |
//! | one-sided, 2nd order | 0, ±1, ±2             | O(h²)  |
//! | Richardson central   | −1, −½, +½, +1        | O(h⁴)  |
//! | Richardson one-sided | 0, ±½, ±1, ±2         | O(h³)  |
//!
//! When a finite bound leaves less than the stencil's reach on one side, the one-sided variant
//! of the same order is used on the other side, with the step shrunk to the room available there.
//! A coordinate already outside its bounds is differenced as if unbounded.

/// Which family of difference quotient to build.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Formula {
    /// First order: forward, or backward next to an upper bound.
    Forward,
    /// Second order: central, or the one-sided three-point formula next to a bound.
    Central,
    /// Richardson extrapolation of the central (or one-sided second-order) quotient.
    Richardson,
}

/// The nodes and weights of one difference quotient along one coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Stencil {
    centre_weight: f64,
    points: [f64; 4],
    weights: [f64; 4],
    len: usize,
}

impl Stencil {
    /// The stencil of `formula` at `x` with step `step`, kept inside `[lower, upper]` when
    /// `respect_bounds` and `x` lies in the interval (outside, the function is evidently defined
    /// at `x` and the bounds are ignored); `None` when the bounds leave no room at all
    /// (`lower = upper = x`) or the step vanishes next to `x` in floating point.
    pub(crate) fn new(
        formula: Formula,
        x: f64,
        lower: f64,
        upper: f64,
        step: f64,
        respect_bounds: bool,
    ) -> Option<Self> {
        let respect_bounds = respect_bounds && (lower..=upper).contains(&x);
        let (room_down, room_up) = if respect_bounds {
            ((x - lower).max(0.0), (upper - x).max(0.0))
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        let (direction, room) = if room_up >= room_down {
            (1.0, room_up)
        } else {
            (-1.0, room_down)
        };
        let stencil = match formula {
            Formula::Forward if room_up >= step => Self::one_sided_first(x, 1.0, step),
            Formula::Forward if room_down >= step => Self::one_sided_first(x, -1.0, step),
            Formula::Forward if room > 0.0 => Self::one_sided_first(x, direction, room),
            Formula::Central | Formula::Richardson if room_up.min(room_down) >= step => {
                if formula == Formula::Central {
                    Self::central(x, step)
                } else {
                    Self::richardson_central(x, step)
                }
            }
            Formula::Central | Formula::Richardson if room > 0.0 => {
                let step = step.min(0.5 * room);
                if formula == Formula::Central {
                    Self::one_sided_second(x, direction, step)
                } else {
                    Self::richardson_one_sided(x, direction, step)
                }
            }
            _ => None,
        }?;
        Some(if respect_bounds {
            stencil.clamped(lower, upper)
        } else {
            stencil
        })
    }

    /// `w₀`, the weight of `f(µ)` itself (zero for the central formulas).
    pub(crate) fn centre_weight(&self) -> f64 {
        self.centre_weight
    }

    /// The perturbed coordinates `pₖ` with their weights `wₖ`.
    pub(crate) fn nodes(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.points[..self.len]
            .iter()
            .copied()
            .zip(self.weights[..self.len].iter().copied())
    }

    /// Builds a stencil from offsets (in units of the step) and weights (in units of `1/step`),
    /// with the step rounded so that `x + step` is exactly representable; `None` when the step
    /// vanishes in that rounding.
    fn build(x: f64, direction: f64, step: f64, centre: f64, nodes: &[(f64, f64)]) -> Option<Self> {
        let step = ((x + direction * step) - x) * direction;
        if step.is_nan() || step <= 0.0 {
            return None;
        }
        let mut stencil = Self {
            centre_weight: direction * centre / step,
            points: [x; 4],
            weights: [0.0; 4],
            len: nodes.len(),
        };
        for (k, (offset, weight)) in nodes.iter().enumerate() {
            stencil.points[k] = x + direction * offset * step;
            stencil.weights[k] = direction * weight / step;
        }
        Some(stencil)
    }

    fn one_sided_first(x: f64, direction: f64, step: f64) -> Option<Self> {
        Self::build(x, direction, step, -1.0, &[(1.0, 1.0)])
    }

    fn central(x: f64, step: f64) -> Option<Self> {
        Self::build(x, 1.0, step, 0.0, &[(1.0, 0.5), (-1.0, -0.5)])
    }

    fn one_sided_second(x: f64, direction: f64, step: f64) -> Option<Self> {
        Self::build(x, direction, step, -1.5, &[(1.0, 2.0), (2.0, -0.5)])
    }

    fn richardson_central(x: f64, step: f64) -> Option<Self> {
        let (near, far) = (8.0 / 6.0, 1.0 / 6.0);
        Self::build(
            x,
            1.0,
            step,
            0.0,
            &[(0.5, near), (-0.5, -near), (1.0, -far), (-1.0, far)],
        )
    }

    fn richardson_one_sided(x: f64, direction: f64, step: f64) -> Option<Self> {
        Self::build(
            x,
            direction,
            step,
            -21.0 / 6.0,
            &[(0.5, 32.0 / 6.0), (1.0, -2.0), (2.0, 1.0 / 6.0)],
        )
    }

    /// Clamps every node into the bounds (a no-op up to the rounding of `x + k·step`).
    fn clamped(mut self, lower: f64, upper: f64) -> Self {
        for point in &mut self.points[..self.len] {
            *point = point.clamp(lower, upper);
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Applies a stencil to `f` at `x`.
    fn apply(stencil: &Stencil, f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let centre = if stencil.centre_weight() == 0.0 {
            0.0
        } else {
            stencil.centre_weight() * f(x)
        };
        centre + stencil.nodes().map(|(p, w)| w * f(p)).sum::<f64>()
    }

    /// Every formula differentiates polynomials up to its order exactly (up to rounding).
    #[test]
    fn formulas_are_exact_on_polynomials_of_their_order() {
        let cases = [
            (Formula::Forward, 1, 0.0, f64::INFINITY, 1e-8),
            (Formula::Forward, 1, f64::NEG_INFINITY, 1.0, 1e-8),
            (Formula::Central, 2, f64::NEG_INFINITY, f64::INFINITY, 1e-10),
            (Formula::Central, 2, 1.0, f64::INFINITY, 1e-10),
            (Formula::Central, 2, f64::NEG_INFINITY, 1.0, 1e-10),
            (
                Formula::Richardson,
                4,
                f64::NEG_INFINITY,
                f64::INFINITY,
                1e-10,
            ),
            (Formula::Richardson, 3, 1.0, f64::INFINITY, 1e-10),
            (Formula::Richardson, 3, f64::NEG_INFINITY, 1.0, 1e-10),
        ];
        for (formula, degree, lower, upper, tolerance) in cases {
            let x = 1.0;
            let stencil = Stencil::new(formula, x, lower, upper, 1e-2, true).unwrap();
            for point in stencil.nodes().map(|(p, _)| p) {
                assert!((lower..=upper).contains(&point), "{formula:?} left the box");
            }
            let f = |t: f64| {
                (0..=degree)
                    .map(|k| (k + 1) as f64 * t.powi(k))
                    .sum::<f64>()
            };
            let exact: f64 = (1..=degree).map(|k| ((k + 1) * k) as f64).sum();
            let value = apply(&stencil, f, x);
            assert!(
                (value - exact).abs() < tolerance * exact,
                "{formula:?} on [{lower}, {upper}]: {value} vs {exact}"
            );
        }
    }

    #[test]
    fn a_narrow_box_shrinks_the_step_and_a_point_box_gives_none() {
        let stencil = Stencil::new(Formula::Central, 0.0, -1e-9, 1e-8, 1e-3, true).unwrap();
        for (point, _) in stencil.nodes() {
            assert!((-1e-9..=1e-8).contains(&point));
        }
        assert!((apply(&stencil, |t| 3.0 * t + t * t, 0.0) - 3.0).abs() < 1e-6);
        assert!(Stencil::new(Formula::Forward, 2.0, 2.0, 2.0, 1e-3, true).is_none());
        let outside = Stencil::new(Formula::Central, -1.0, 2.0, 50.0, 1e-3, true).unwrap();
        assert!((apply(&outside, |t| t * t, -1.0) + 2.0).abs() < 1e-9);
        assert!(Stencil::new(Formula::Central, 2.0, 2.0, 2.0, 1e-3, false).is_some());
    }
}
