//! Size caps of Python-defined problems, so that an absurd size raises `InvalidInput` instead of
//! aborting the interpreter on an allocation: the solvers hold the curvature as a dense m × m
//! matrix and every Jacobian of rows as a dense rows × m one.

use pyo3::PyResult;

use crate::errors::invalid;

/// Most decision variables m of a Python-defined problem or OCP (the dense curvature then holds
/// 25 M entries, 200 MB; the `Problem` docstring states the number).
pub const MAX_VARIABLES: usize = 5_000;

/// Most entries of one dense Jacobian (rows × m), 200 MB.
pub const MAX_JACOBIAN_ENTRIES: usize = 25_000_000;

/// Checks that `variables` is within [1, [`MAX_VARIABLES`]].
pub fn check_variables(what: &str, variables: usize) -> PyResult<()> {
    if variables == 0 || variables > MAX_VARIABLES {
        return Err(invalid(
            what,
            format!(
                "gives {variables} decision variables; a Python-defined problem has 1 to {MAX_VARIABLES}"
            ),
        ));
    }
    Ok(())
}

/// Checks that a dense Jacobian of `rows` × `variables` stays within [`MAX_JACOBIAN_ENTRIES`].
pub fn check_rows(what: &str, rows: usize, variables: usize) -> PyResult<()> {
    if rows.saturating_mul(variables) > MAX_JACOBIAN_ENTRIES {
        return Err(invalid(
            what,
            format!(
                "{rows} rows of {variables} variables exceed the {MAX_JACOBIAN_ENTRIES} entries of a dense Jacobian"
            ),
        ));
    }
    Ok(())
}

/// `value` (a Python integer) as a count or size; `what` names the argument.
pub fn count(what: &str, value: i64) -> PyResult<usize> {
    usize::try_from(value)
        .map_err(|_| invalid(what, format!("must be a non-negative integer, got {value}")))
}
