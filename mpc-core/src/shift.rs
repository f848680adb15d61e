//! The capability a receding-horizon runner needs: which part of µ is applied, and how a
//! solution shifts into the next cycle's warm start.

use crate::Problem;

/// A problem solved once per control cycle whose decision µ begins with the input applied now.
///
/// The default [`Shift::shift`] treats µ as a sequence of inputs `[u_0; …; u_{N−1}]` of
/// [`Shift::input_dimension`] entries each: it drops `u_0` and repeats the last input.
pub trait Shift: Problem {
    /// Entries of the input `u_0` at the head of µ, applied each cycle.
    fn input_dimension(&self) -> usize;

    /// Turns the solution of one cycle into the warm start of the next, in place (no
    /// allocation).
    fn shift(&self, mu: &mut [f64]) {
        let nu = self.input_dimension();
        if nu == 0 || mu.len() < 2 * nu {
            return;
        }
        mu.rotate_left(nu);
        let last = mu.len() - nu;
        mu.copy_within(last - nu..last, last);
    }
}
