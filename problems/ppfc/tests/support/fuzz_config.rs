//! The configuration every fuzz target of the crate shares: `PPFC_FUZZ_CASES` cases (a default
//! per target, small enough for `cargo test`), a fixed seed, no failure files. The campaign:
//! `PPFC_FUZZ_CASES=1000000 cargo test --release --workspace fuzz_`.

use proptest::test_runner::{Config, RngSeed};

/// `PPFC_FUZZ_CASES` cases (`default_cases` when unset) from the seed 0x5AFE_0016.
pub fn fuzz_config(default_cases: u32) -> Config {
    let cases = std::env::var("PPFC_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default_cases);
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x5AFE_0016),
        failure_persistence: None,
        ..Config::default()
    }
}
