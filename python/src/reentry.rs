//! Refusing a solve of a problem from inside one of that problem's own callbacks: each level of
//! such a recursion would fail and the outer levels go on, without end.

use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::PyResult;

use crate::errors::invalid;

/// Held while a problem is solved or checked; a second one for the same problem is refused.
pub struct SolveGuard<'a>(&'a AtomicBool);

impl<'a> SolveGuard<'a> {
    /// Marks the problem whose flag is `busy` as in use.
    ///
    /// # Errors
    /// `InvalidInput` naming `what` when the problem is already being solved or checked: a
    /// callback of the problem called `solve` (or `check_derivatives`) on it again, or another
    /// thread is solving it.
    pub fn enter(busy: &'a AtomicBool, what: &str) -> PyResult<Self> {
        if busy.swap(true, Ordering::Acquire) {
            return Err(invalid(
                what,
                "is already being solved or checked (a callback of this problem called solve or \
                 check_derivatives on it again, or another thread is solving it): re-entrant \
                 solves of one problem are refused; build a second problem for a nested solve",
            ));
        }
        Ok(Self(busy))
    }
}

impl Drop for SolveGuard<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}
