//! Regression tests of issue #30's contact items: the contact stop moves the nozzle away from the
//! skin whatever the tool axis (1), every run starts clear of the skin (2), and no valid
//! layer-height setting makes a loop that drives the nozzle into it (3). Small rasters, so that
//! the closed loops stay short in a debug build.

use std::fmt::Write as _;
use std::path::PathBuf;

use nalgebra::Vector3;
use ppfc::experiment::{apply_to_path, ForearmSurface, RasterConfig};
use ppfc::ExternalController;
use ppfc::{
    run_scenario, ExperimentSetup, LayerHeightController, PlantConfig, ScenarioConfig,
    ScenarioOutcome, SimulatedRobot, StopReason, SurfaceShift,
};
use proptest::prelude::*;

#[path = "support/fuzz_config.rs"]
mod fuzz;

/// The default scenario on a 4 mm × 1 mm raster.
fn small() -> ScenarioConfig {
    let mut config = ScenarioConfig::default();
    config.raster = RasterConfig {
        axial_length: 0.004,
        arc_width: 0.001,
        ..config.raster
    };
    config
}

/// How deep (m, 0 outside) the true nozzle of each cycle is in the skin.
fn penetrations(outcome: &ScenarioOutcome) -> Vec<f64> {
    outcome.log.cycles.iter().map(|c| c.penetration).collect()
}

/// The scenario's camera path with every normal flipped (the tool axis pointing away from the
/// skin, which the path parser accepts), written as a CSV file.
fn upward_normals_csv(config: &ScenarioConfig) -> PathBuf {
    let surface = ForearmSurface::new(&config.surface).unwrap();
    let print = config.raster.generate(&surface).unwrap();
    let path = apply_to_path(&print.path, &config.calibration.transform().unwrap()).unwrap();
    let mut text = String::from("x,y,z,nx,ny,nz\n");
    for (p, n) in path.points().iter().zip(path.normals()) {
        let _ = writeln!(text, "{},{},{},{},{},{}", p.x, p.y, p.z, -n.x, -n.y, -n.z);
    }
    let file = std::env::temp_dir().join(format!("ppfc-upward-{}.csv", std::process::id()));
    std::fs::write(&file, text).unwrap();
    file
}

#[test]
fn the_contact_stop_backs_away_from_the_skin_with_upward_path_normals() {
    // The skin rises 3 mm into the nozzle at 0.2 s. The tool axis points up, so the old retract
    // along −n drove the nozzle down through the skin (37 mm from a 0.07 mm contact).
    let mut config = small();
    let file = upward_normals_csv(&config);
    config.run.path_csv = Some(file.clone());
    config.surface_shift = Some(SurfaceShift {
        time: 0.2,
        translation: [0.0, 0.0, 3e-3],
    });
    let outcome = run_scenario(&config, &mut |_| {}).unwrap();
    std::fs::remove_file(file).ok();
    let m = &outcome.metrics;
    assert_eq!(m.stop_reason, Some(StopReason::SurfaceContact), "{m:?}");
    assert!(m.stopped_safely, "{m:?}");
    let depth = penetrations(&outcome);
    let contact = depth.iter().position(|d| *d > 0.0).unwrap();
    // From the contact on the nozzle only moves outwards, and it ends clear.
    for (k, pair) in depth[contact..].windows(2).enumerate() {
        assert!(pair[1] <= pair[0] + 1e-9, "cycle {}: {pair:?}", contact + k);
    }
    assert_eq!(*depth.last().unwrap(), 0.0, "{depth:?}");
    // Clear of the risen skin by twice the minimum layer height, although no reading along the
    // tool axis (pointing up) ever saw it.
    let surface = ForearmSurface::new(&config.surface).unwrap();
    let last = outcome.log.cycles.last().unwrap();
    let clearance = surface.implicit(&(last.true_position - Vector3::new(0.0, 0.0, 3e-3)));
    assert!(
        clearance >= 2.0 * config.contact.min_layer_height - 1e-6,
        "{clearance}"
    );
}

#[test]
fn a_rotated_calibration_never_takes_the_nozzle_into_the_skin() {
    // A calibration rotated by 1.6, 2.5 or π rad puts the camera path through the forearm with
    // the tool axis pointing up or sideways: the old retract took the nozzle 15 to 34 mm in, and
    // the PPFC pulled the lifted start back onto the path at 80 mm/s (1.1 mm deep) before the
    // skin guard.
    for rotation in [1.6, 2.5, std::f64::consts::PI] {
        let mut config = small();
        config.calibration.rotation = rotation;
        config.run.max_duration = 3.0;
        let outcome = match run_scenario(&config, &mut |_| {}) {
            Ok(outcome) => outcome,
            // A start the approach cannot clear is refused before the first cycle, with why.
            Err(e) => {
                let text = e.to_string();
                let named = text.contains("start pose") || text.contains("initial configuration");
                assert!(named, "{rotation}: {text}");
                continue;
            }
        };
        let m = &outcome.metrics;
        assert!(m.path_completed || m.stopped_safely, "{rotation}: {m:?}");
        let depth = penetrations(&outcome);
        assert_eq!(depth[0], 0.0, "{rotation}: starts inside");
        let deepest = depth.iter().copied().fold(0.0, f64::max);
        assert!(deepest < 0.1e-3, "{rotation}: {deepest} m deep");
        assert_eq!(*depth.last().unwrap(), 0.0, "{rotation}: ends inside");
    }
}

/// The true clearance (m) of the set-up's start pose: the implicit function of the true skin at
/// the nozzle (positive outside).
fn start_clearance(config: &ScenarioConfig) -> f64 {
    let setup = ExperimentSetup::new(config).unwrap();
    let mut kinematics = setup.chain.workspace();
    setup.chain.update(&setup.start, &mut kinematics).unwrap();
    setup.surface.implicit(kinematics.position())
}

#[test]
fn every_seed_starts_clear_of_the_skin() {
    // 12 of seeds 0–19 started 0.2–1.76 mm inside the skin: the camera path lies below it.
    let mut lifted = 0;
    for seed in 0..20 {
        let mut config = ScenarioConfig::default();
        config.calibration.seed = seed;
        config.sensor.seed = seed;
        config.plant.seed = seed;
        let setup = ExperimentSetup::new(&config).unwrap();
        lifted += usize::from(setup.start_lift > 0.0);
        let clearance = start_clearance(&config);
        let wanted = config.layer_height.desired_height;
        assert!(
            clearance >= wanted - 1e-6,
            "seed {seed}: starts {clearance} m from the skin"
        );
    }
    assert!(lifted > 0, "no seed needed the approach");
}

#[test]
fn a_one_metre_raster_starts_clear_of_the_skin() {
    // A valid 1 m raster started 6.8 mm inside at the default seed.
    let mut config = ScenarioConfig::default();
    config.raster.axial_length = 1.0;
    let clearance = match ExperimentSetup::new(&config) {
        Ok(_) => start_clearance(&config),
        Err(e) => panic!("refused: {e}"),
    };
    assert!(
        clearance >= config.layer_height.desired_height - 1e-6,
        "{clearance}"
    );
}

#[test]
fn a_run_from_below_the_skin_starts_clear_and_never_touches_it() {
    // Seed 7 started 1.76 mm inside and stopped after 19 cycles (`surface_contact`).
    let mut config = small();
    config.calibration.seed = 7;
    config.sensor.seed = 7;
    config.plant.seed = 7;
    let outcome = run_scenario(&config, &mut |_| {}).unwrap();
    let m = &outcome.metrics;
    assert!(m.path_completed, "{m:?}");
    assert_eq!(m.events["surface_contact"], 0, "{m:?}");
    assert_eq!(m.events["surface_penetration"], 0, "{m:?}");
    assert_eq!(m.max_violation.surface_penetration, 0.0);
}

#[test]
fn unstable_layer_height_settings_are_refused_with_the_keys_that_make_them() {
    let mut fast = ScenarioConfig::default();
    fast.layer_height.gain = 1000.0;
    fast.layer_height.max_speed = 1.0;
    fast.layer_height.max_correction = 0.1;
    let mut slow_period = ScenarioConfig::default();
    slow_period.controller.dt = 1.0;
    let mut slow_plant = ScenarioConfig::default();
    slow_plant.plant.latency = 1.0;
    slow_plant.plant.time_constant = 1.0;
    let mut hard_braking = ScenarioConfig::default();
    hard_braking.layer_height.gain = 15.0;
    hard_braking.layer_height.max_speed = 1.0;
    for (config, names) in [
        (fast, &["[layer_height] gain", "dt"][..]),
        (
            slow_period,
            &["[layer_height] gain", "[controller] dt = 1"][..],
        ),
        (
            slow_plant,
            &["[layer_height] gain", "latency", "time_constant"][..],
        ),
        (hard_braking, &["[layer_height] gain", "max_speed"][..]),
    ] {
        let error = config.validate().unwrap_err().to_string();
        for name in names {
            assert!(error.contains(name), "{name} not in: {error}");
        }
    }
}

#[test]
fn the_stiffest_accepted_layer_height_loop_keeps_off_the_skin() {
    // The largest gain and speed the loop check accepts at the default period and plant.
    let mut config = small();
    let delay = config.controller.dt + config.plant.latency + config.plant.time_constant;
    config.layer_height.gain = LayerHeightController::MAX_LOOP_GAIN / delay * (1.0 - 1e-9);
    config.layer_height.max_speed =
        LayerHeightController::MAX_DEMANDED_DECELERATION / config.layer_height.gain;
    config.layer_height.max_correction = 0.1;
    config.validate().unwrap();
    let outcome = run_scenario(&config, &mut |_| {}).unwrap();
    let m = &outcome.metrics;
    assert!(m.path_completed, "{m:?}");
    assert_eq!(m.events["surface_contact"], 0, "{m:?}");
    assert_eq!(m.max_violation.surface_penetration, 0.0);
}

/// The layer-height loop alone: one joint standing for the height above the skin (m), the law
/// (22) commanding it through the simulated plant's latency and lag. The lowest height reached
/// in `seconds` from `start` (m).
fn lowest_height(
    law: &mut LayerHeightController,
    plant: PlantConfig,
    dt: f64,
    start: f64,
    seconds: f64,
) -> f64 {
    let mut robot = SimulatedRobot::new(plant, &[start], dt).unwrap();
    let mut lowest = start;
    for _ in 0..(seconds / dt).ceil() as usize {
        let height = robot.positions()[0];
        // Positive speed is along n, towards the skin: the height falls.
        let speed = law.normal_speed(Some(height), dt);
        robot.advance(&[-speed], dt);
        lowest = lowest.min(robot.positions()[0]);
    }
    lowest
}

proptest! {
    #![proptest_config(fuzz::fuzz_config(64))]

    /// Over the valid ranges of the period, latency, lag, correction and h_d, and every gain and
    /// speed the loop check accepts there (drawn as fractions of the largest ones it accepts): the
    /// nozzle never goes below the lower of its start and h_d.
    #[test]
    fn fuzz_accepted_layer_height_loops_never_overshoot_into_the_skin(
        gain_fraction in 0.0..=1.0f64,
        speed_fraction in 0.0..=1.0f64,
        max_correction in 0.0..0.1f64,
        desired_height in 0.0..0.1f64,
        log_dt in -3.0..0.0f64,
        latency in prop_oneof![Just(0.0), 0.0..0.3f64],
        time_constant in prop_oneof![Just(0.0), 0.0..0.3f64],
        start in 0.0..0.1f64,
    ) {
        let dt = 10f64.powf(log_dt);
        let plant = PlantConfig { latency, time_constant, position_noise: 0.0, ..PlantConfig::default() };
        plant.validate_for_period(dt).unwrap();
        let delay = dt + latency + time_constant;
        let mut law = LayerHeightController::default();
        law.gain = gain_fraction * (LayerHeightController::MAX_LOOP_GAIN / delay).min(1000.0);
        let fastest = if law.gain > 0.0 {
            LayerHeightController::MAX_DEMANDED_DECELERATION / law.gain
        } else {
            1.0
        };
        law.max_speed = speed_fraction * fastest.min(1.0);
        law.max_correction = max_correction;
        law.desired_height = desired_height;
        law.validate().unwrap();
        law.validate_loop(dt, latency + time_constant).unwrap();
        // Forty response times (an approach at the largest loop gain settles in about eight),
        // between 1 and 4 s of simulated time.
        let settle = (40.0 * delay).clamp(1.0, 4.0);
        let lowest = lowest_height(&mut law, plant, dt, start, settle);
        let floor = start.min(desired_height);
        prop_assert!(lowest >= floor - 1e-9 - 1e-6 * floor, "{lowest} below {floor}");
    }
}

#[test]
fn the_law_never_steps_past_h_d_in_one_cycle_whatever_its_gain() {
    // Without the loop check (a library caller): a gain beyond 1/∆t is cut to the error itself.
    let mut law = LayerHeightController::default();
    law.gain = 1000.0;
    law.max_speed = 1.0;
    let dt = 1.0;
    let error = 2e-3;
    let speed = law.normal_speed(Some(law.desired_height + error), dt);
    assert!((speed * dt - error).abs() < 1e-15, "{speed}");
}
