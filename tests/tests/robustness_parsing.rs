//! Bad input never panics: property tests over path CSV, scenario TOML and URDF parsing.

use mpc_kinematics::{Chain, PANDA_URDF};
use ppfc::{DesiredPath, ScenarioConfig};
use proptest::prelude::*;

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        (-1.0f64..1.0).prop_map(|v| format!("{v:.6}")),
        Just("nan".to_owned()),
        Just("inf".to_owned()),
        Just("".to_owned()),
        "[a-z,]{0,3}".prop_map(|s| s),
    ]
}

fn csv_line() -> impl Strategy<Value = String> {
    prop::collection::vec(number(), 0..8).prop_map(|fields| fields.join(","))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn path_csv_never_panics(lines in prop::collection::vec(csv_line(), 0..12)) {
        let text = lines.join("\n");
        if let Ok(path) = DesiredPath::from_csv_str(&text, "fuzz.csv") {
            prop_assert!(path.segment_count() >= 1);
            prop_assert!(path.segments().iter().all(|s| s.length > 0.0 && s.angle.is_finite()));
        }
    }

    #[test]
    fn path_csv_of_random_numeric_paths_is_valid_or_named(
        rows in prop::collection::vec(prop::array::uniform6(-1.0f64..1.0), 0..20)
    ) {
        let text: String = rows
            .iter()
            .map(|r| r.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(","))
            .collect::<Vec<_>>()
            .join("\n");
        match DesiredPath::from_csv_str(&text, "fuzz.csv") {
            Ok(path) => prop_assert!(path.length() > 0.0),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn scenario_toml_never_panics(text in "[\\[\\]a-z_=. 0-9\"\\n-]{0,200}") {
        let _ = ScenarioConfig::from_toml_str(&text, "fuzz.toml");
    }

    #[test]
    fn scenario_toml_with_random_values_is_rejected_or_runs_validation(
        field in prop::sample::select(vec!["horizon", "dt", "k_d", "k_v", "desired_speed"]),
        value in prop_oneof![Just("-1".to_owned()), Just("0".to_owned()), Just("1e400".to_owned()), Just("\"x\"".to_owned()), Just("nan".to_owned())],
    ) {
        let text = format!("[controller]\n{field} = {value}\n");
        if let Ok(config) = ScenarioConfig::from_toml_str(&text, "fuzz.toml") {
            let _ = config.controller.validate();
        }
    }

    #[test]
    fn urdf_mutations_never_panic(cut in 0usize..PANDA_URDF.len(), junk in "[<>/a-z =\"0-9.-]{0,20}") {
        let mut text = PANDA_URDF[..cut].to_owned();
        text.push_str(&junk);
        text.push_str(&PANDA_URDF[cut..]);
        let _ = Chain::from_urdf_str(&text, "panda_link0", "panda_link8");
        let _ = Chain::from_urdf_str(&PANDA_URDF[..cut], "panda_link0", "panda_link8");
    }
}
