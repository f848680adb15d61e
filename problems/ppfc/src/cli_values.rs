//! Parsers of the command line's numeric values: a negative or out-of-range value is an error
//! saying what would be valid (instead of clap's "unexpected argument").

/// A parser of an integer option in lo..=hi (`what` names it in the message), so that a negative
/// or out-of-range value is an error saying what would be valid.
pub fn integer_in(
    what: &'static str,
    lo: usize,
    hi: usize,
) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
    move |text| {
        text.trim()
            .parse::<i128>()
            .ok()
            .and_then(|v| usize::try_from(v).ok())
            .filter(|v| (lo..=hi).contains(v))
            .ok_or_else(|| {
                format!("{text} is not a valid {what}: must be an integer in {lo}..={hi}")
            })
    }
}

/// The parser of `--seed`: any integer in 0..=2⁶⁴ − 1.
pub fn seed(text: &str) -> Result<u64, String> {
    text.trim().parse::<u64>().map_err(|_| {
        format!(
            "{text} is not a valid seed: must be an integer in 0..={}",
            u64::MAX
        )
    })
}
