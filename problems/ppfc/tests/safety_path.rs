//! Issue #16, path validation and registration (items 5, 10 and 12): regression tests.

use nalgebra::{Isometry3, Point3, Vector3};
use ppfc::experiment::icp;
use ppfc::{DesiredPath, ExperimentSetup, PathError, ScenarioConfig};

/// A CSV line `x,y,z,nx,ny,nz`.
fn row(p: &Vector3<f64>, n: &Vector3<f64>) -> String {
    format!("{},{},{},{},{},{}\n", p.x, p.y, p.z, n.x, n.y, n.z)
}

/// The innermost error of a CSV error, with its line.
fn at_line(error: PathError) -> (usize, PathError) {
    match error {
        PathError::CsvValue { line, error, .. } => (line, *error),
        other => panic!("expected a CSV value error, got {other:?}"),
    }
}

#[test]
fn a_straight_path_with_normals_0_57_degrees_off_the_travel_direction_is_rejected() {
    // The path: 34 mm along x, every normal (1, 0, 0.01), 0.573° from the travel
    // direction; it was accepted and the nozzle dove 205 mm.
    let points: Vec<_> = (0..=136)
        .map(|i| Vector3::new(0.4 + 0.25e-3 * f64::from(i), 0.0, 0.3))
        .collect();
    let normals = vec![Vector3::new(1.0, 0.0, 0.01); points.len()];
    let err = DesiredPath::new(points.clone(), normals).unwrap_err();
    match err {
        PathError::NormalNearSegment {
            index: 0,
            segment: 0,
            angle_deg,
            limit_deg,
        } => {
            assert!((angle_deg - 0.01f64.atan().to_degrees()).abs() < 1e-9);
            assert_eq!(limit_deg, 60.0);
        }
        other => panic!("{other:?}"),
    }
    // The same path with surface normals is accepted.
    assert!(DesiredPath::new(points, vec![Vector3::new(0.0, 0.0, -1.0); 137]).is_ok());
}

#[test]
fn nearly_parallel_normals_on_the_first_segment_are_rejected() {
    let points: Vec<_> = (0..20)
        .map(|i| Vector3::new(1e-3 * f64::from(i), 0.0, 0.0))
        .collect();
    let mut normals = vec![Vector3::z(); 20];
    normals[0] = Vector3::new(1.0, 1e-4, 1e-3);
    normals[1] = Vector3::new(-1.0, 0.0, 2e-3);
    let err = DesiredPath::new(points, normals).unwrap_err();
    assert!(
        matches!(err, PathError::NormalNearSegment { index: 0, segment: 0, angle_deg, .. } if angle_deg < 0.1),
        "{err:?}"
    );
}

#[test]
fn tangents_written_into_the_normal_columns_are_rejected_naming_the_line() {
    // An arc of 10 mm radius; the normal columns hold its central-difference tangents, which
    // are not exactly along the chords (validation used to reject only exactly parallel ones).
    let at = |t: f64| Vector3::new(0.01 * t.cos(), 0.01 * t.sin(), 0.0);
    let mut text = String::from("# an arc\nx,y,z,nx,ny,nz\n");
    for i in 0..30 {
        let t = 0.05 * f64::from(i);
        text.push_str(&row(&at(t), &(at(t + 0.01) - at(t - 0.01))));
    }
    let (line, err) = at_line(DesiredPath::from_csv_str(&text, "arc.csv").unwrap_err());
    assert_eq!(line, 3);
    assert!(
        matches!(err, PathError::NormalNearSegment { index: 0, angle_deg, limit_deg, .. }
            if angle_deg < 2.0 && limit_deg == 60.0),
        "{err:?}"
    );
    let message = DesiredPath::from_csv_str(&text, "arc.csv")
        .unwrap_err()
        .to_string();
    assert!(message.starts_with("arc.csv, line 3: path point 0: the normal is "));
    assert!(message.contains("it must be at least 60° from the adjacent segments"));
}

#[test]
fn huge_coordinates_and_normals_are_rejected() {
    let text = "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n1e308,0,0,0,0,1\n0.002,0,0,0,0,1\n";
    let (line, err) = at_line(DesiredPath::from_csv_str(text, "far.csv").unwrap_err());
    assert_eq!(line, 3);
    assert!(
        matches!(err, PathError::CoordinateOutOfRange { index: 1, field: "x", value, limit }
            if value == 1e308 && limit == 100.0),
        "{err:?}"
    );
    // A normal of length 1e200 used to normalise to zero (its squared length overflows).
    let text = "0,0,0,0,0,1\n0.001,0,0,0,1e200,1e200\n";
    let (line, err) = at_line(DesiredPath::from_csv_str(text, "long.csv").unwrap_err());
    assert_eq!(line, 2);
    match err {
        PathError::NormalTooLong { index: 1, norm, .. } => {
            assert!((norm / (1e200 * 2f64.sqrt()) - 1.0).abs() < 1e-15, "{norm}")
        }
        other => panic!("{other:?}"),
    }
    // Tiny normals: the length is reported, not an underflowed zero.
    let err = DesiredPath::new(
        vec![Vector3::zeros(), Vector3::x() * 1e-3],
        vec![Vector3::z(), Vector3::z() * 1e-200],
    )
    .unwrap_err();
    assert_eq!(
        err,
        PathError::ZeroNormal {
            index: 1,
            norm: 1e-200
        }
    );
}

#[test]
fn csv_errors_name_the_line_the_file_and_what_is_valid() {
    // Point 3 is on line 7.
    let text = "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n\n0.001,0,0,0,0,1\n# note\n0.002,0,0,0,0,1\n\
                0.003,0,0,0,nan,1\n";
    let err = DesiredPath::from_csv_str(text, "p.csv").unwrap_err();
    assert_eq!(
        err.to_string(),
        "p.csv, line 7: path point 3: ny is not finite (NaN); expected a finite number"
    );
    let text = "0,0,0,0,0,1\n0.001,0,0,0,0,1\n0.002,0,0,0,0,-1\n";
    let (line, _) = at_line(DesiredPath::from_csv_str(text, "p.csv").unwrap_err());
    assert_eq!(line, 2);
    // Too few points: the file, the data lines found and what is needed.
    let err = DesiredPath::from_csv_str("x,y,z,nx,ny,nz\n0,0,0,0,0,1\n", "one.csv").unwrap_err();
    assert_eq!(
        err.to_string(),
        "one.csv: a desired path needs at least two distinct points, got 1 from 1 data line(s) \
         (one point `x,y,z,nx,ny,nz` per line, m)"
    );
    // Every number quoted: read as numbers, not as header lines.
    let text = "\"0\",\"0\",\"0\",\"0\",\"0\",\"1\"\n\"0.001\",\"0\",\"0\",\"0\",\"0\",\"1\"\n";
    let path = DesiredPath::from_csv_str(text, "quoted.csv").unwrap();
    assert_eq!(path.points()[1], Vector3::new(0.001, 0.0, 0.0));
    // Only the first line may be a header.
    let text = "x,y,z,nx,ny,nz\nx,y,z,nx,ny,nz\n0,0,0,0,0,1\n0.001,0,0,0,0,1\n";
    let err = DesiredPath::from_csv_str(text, "h.csv").unwrap_err();
    assert_eq!(
        err.to_string(),
        "h.csv, line 2: column 1 (`x`) `x` is not a number: expected a decimal number such as \
         0.0125 (m); only the first line may be a header"
    );
}

#[test]
fn the_default_scenario_still_builds() {
    ExperimentSetup::new(&ScenarioConfig::default()).unwrap();
}

#[test]
fn icp_stays_fast_on_degenerate_clouds_of_200_000_points() {
    // A straight line along x and a path alternating between two points: with the kd-tree's
    // splits on their constant coordinates degenerate, each pairing scanned a large part of the
    // cloud (minutes here; over 10 minutes for 10⁶ points).
    let n = 200_000;
    let moved = Isometry3::new(Vector3::new(1e-5, 2e-5, 3e-5), Vector3::new(0.0, 0.0, 1e-3));
    let line: Vec<_> = (0..n)
        .map(|i| Vector3::new(1.7e-7 * f64::from(i), 0.0, 0.0))
        .collect();
    let alternating: Vec<_> = (0..n)
        .map(|i| Vector3::new(1e-3 * f64::from(i % 2), 0.0, 0.0))
        .collect();
    for target in [&line, &alternating] {
        let source: Vec<_> = (0..20_000)
            .map(|i| moved.transform_point(&Point3::from(target[i * 10])).coords)
            .collect();
        let result = icp(&source, target, 100, 1e-12).unwrap();
        assert!(result.rms.is_finite() && result.iterations >= 1);
    }
}
