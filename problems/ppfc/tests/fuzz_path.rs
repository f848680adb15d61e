//! Fuzzing of the desired path (issue #16, items 5, 10 and 12): adversarial CSV texts (random
//! bytes, mutated valid files, quoted fields, huge, NaN and subnormal numbers, extra columns) and
//! adversarial point and normal arrays (duplicates, zero-length segments, normals nearly along
//! their segments, 1e308 and 1e-308 values, antiparallel pairs). Nothing panics, and every path
//! that validates has finite segments of positive length, unit normals at least 60° (the default
//! `PathValidation::min_normal_to_segment_angle_deg`) from the lines of their segments, also
//! along each segment, and Algorithm 1 gives a finite λ for finite query points.
//!
//! Cases: `PPFC_FUZZ_CASES` (default 300), fixed seed. The campaign:
//! `PPFC_FUZZ_CASES=1000000 cargo test --release --workspace fuzz_`.

use nalgebra::Vector3;
use ppfc::DesiredPath;
use proptest::prelude::*;

#[path = "support/fuzz_config.rs"]
mod fuzz_support;
use fuzz_support::fuzz_config;

/// The default smallest angle between a normal and its segment's line (degrees).
const LIMIT_DEG: f64 = 60.0;

/// Values that break naive checks.
const SPECIALS: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    1e308,
    -1e308,
    f64::MAX,
    1e-308,
    5e-324,
    100.0,
    100.000_000_1,
    1e200,
    1e-200,
    1e9,
    1e-9,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
];

/// A number for a CSV field or an array: ordinary, special or any bit pattern.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -0.05f64..0.05,
        2 => prop::sample::select(SPECIALS),
        1 => any::<f64>(),
    ]
}

/// The text of one CSV field.
fn field() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => value().prop_map(|v| v.to_string()),
        2 => value().prop_map(|v| format!("\"{v}\"")),
        1 => value().prop_map(|v| format!("{v:e}")),
        1 => prop::sample::select(vec![
            "", "\"", "\"\"", "nan", "NaN", "inf", "-infinity", "1e309", "0x10", "1_000", "x",
            "nz", " 1 ", "\"0.1", "+.5", "5.", "-", "1e", "′", "\u{feff}0",
        ])
        .prop_map(str::to_owned),
        1 => "[ -~]{0,6}",
    ]
}

/// One CSV line: usually six fields, sometimes fewer or more, a comment or blank.
fn line() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => prop::collection::vec(field(), 6).prop_map(|f| f.join(",")),
        1 => prop::collection::vec(field(), 0..10).prop_map(|f| f.join(",")),
        1 => prop::sample::select(vec!["", "# comment", "x,y,z,nx,ny,nz", "  ", "\r"])
            .prop_map(str::to_owned),
    ]
}

/// A valid path file: a wavy line on z = 0.3 with surface normals.
fn valid_file(count: usize) -> String {
    let mut text = String::from("x,y,z,nx,ny,nz\n");
    for i in 0..count {
        let t = i as f64 * 0.5e-3;
        let (x, y) = (0.4 + t, 0.002 * (t * 300.0).sin());
        text.push_str(&format!("{x},{y},0.3,0,0,-1\n"));
    }
    text
}

/// A mutation of a text: (position as a fraction of the length, what to do, bytes to insert).
type Mutation = (f64, u8, Vec<u8>);

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for (at, kind, insert) in mutations {
        let i = ((*at * bytes.len() as f64) as usize).min(bytes.len());
        match kind % 3 {
            0 => {
                bytes.splice(i..i, insert.iter().copied());
            }
            1 => {
                let end = (i + insert.len()).min(bytes.len());
                bytes.drain(i..end);
            }
            _ => {
                let end = (i + insert.len()).min(bytes.len());
                bytes.splice(i..end, insert.iter().copied());
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// The properties every accepted path has.
fn check(path: &DesiredPath, queries: &[Vector3<f64>]) -> Result<(), TestCaseError> {
    let limit = LIMIT_DEG.to_radians() - 1e-9;
    let to_line = |n: &Vector3<f64>, e: &Vector3<f64>| n.cross(e).norm().atan2(n.dot(e).abs());
    prop_assert!(path.segment_count() >= 1);
    prop_assert_eq!(path.points().len(), path.segment_count() + 1);
    prop_assert!(path.length().is_finite() && path.length() > 0.0);
    for n in path.normals() {
        prop_assert!((n.norm() - 1.0).abs() < 1e-12, "normal {:?}", n);
    }
    for (k, s) in path.segments().iter().enumerate() {
        prop_assert!(s.start.iter().all(|v| v.is_finite()));
        prop_assert!(
            s.length.is_finite() && s.length > 0.0,
            "segment {} {:?}",
            k,
            s
        );
        for unit in [
            &s.direction,
            &s.normal,
            &s.axis,
            &s.mid_normal,
            &s.plane_normal,
        ] {
            prop_assert!((unit.norm() - 1.0).abs() < 1e-12, "segment {} {:?}", k, s);
        }
        prop_assert!(s.angle.is_finite() && s.angle_rate.is_finite() && s.arc_start.is_finite());
        prop_assert!(s.mid_normal.dot(&s.direction).abs() < 1e-12);
        let ends = [&path.normals()[k], &path.normals()[k + 1]];
        for n in ends {
            prop_assert!(to_line(n, &s.direction) >= limit, "segment {} {:?}", k, s);
        }
        for step in 0..=8 {
            let n = s.interpolated_normal(s.length * f64::from(step) / 8.0);
            prop_assert!(
                to_line(&n, &s.direction) >= limit - 1e-9,
                "segment {} {:?}",
                k,
                s
            );
        }
    }
    for q in queries.iter().chain(path.points()) {
        for k0 in [0, path.segment_count() / 2, path.segment_count() + 3] {
            let (k, lambda) = path.closest_segment(q, k0);
            prop_assert!(k < path.segment_count());
            prop_assert!(lambda.is_finite(), "λ {} for {:?}", lambda, q);
        }
    }
    Ok(())
}

/// Finite query points: near the path and anywhere in the range of `f64`.
fn queries() -> impl Strategy<Value = Vec<Vector3<f64>>> {
    let finite = prop_oneof![
        3 => -1.0f64..1.0,
        1 => prop::sample::select(vec![f64::MAX, -f64::MAX, 1e308, -1e300, 5e-324, 0.0]),
        1 => any::<f64>().prop_filter("finite", |v| v.is_finite()),
    ];
    prop::collection::vec(prop::array::uniform3(finite), 1..4)
        .prop_map(|v| v.into_iter().map(Vector3::from).collect())
}

/// How a point of an adversarial array is made from the previous one.
#[derive(Debug, Clone, Copy)]
enum PointKind {
    /// Anywhere (from [`value`]).
    Raw,
    /// A copy of the previous point.
    Duplicate,
    /// The previous point moved by less than the duplicate distance or just over it.
    Tiny,
    /// The previous point moved 0.5 mm along x.
    Step,
}

/// How a normal of an adversarial array is made.
#[derive(Debug, Clone, Copy)]
enum NormalKind {
    /// Anything (from [`value`]).
    Raw,
    /// Up, slightly perturbed.
    Up,
    /// Along the incoming segment, slightly perturbed.
    AlongSegment,
    /// At about the limit angle from the incoming segment.
    AtLimit,
    /// Antiparallel to the previous normal.
    Antiparallel,
    /// Up, scaled by a huge or tiny factor.
    Scaled,
}

fn point_kind() -> impl Strategy<Value = PointKind> {
    prop_oneof![
        1 => Just(PointKind::Raw),
        1 => Just(PointKind::Duplicate),
        1 => Just(PointKind::Tiny),
        3 => Just(PointKind::Step),
    ]
}

fn normal_kind() -> impl Strategy<Value = NormalKind> {
    prop_oneof![
        1 => Just(NormalKind::Raw),
        4 => Just(NormalKind::Up),
        1 => Just(NormalKind::AlongSegment),
        1 => Just(NormalKind::AtLimit),
        1 => Just(NormalKind::Antiparallel),
        1 => Just(NormalKind::Scaled),
    ]
}

/// One entry of an adversarial array: kinds, raw values and a perturbation in [−1, 1].
type Entry = (PointKind, [f64; 3], NormalKind, [f64; 3], f64);

fn build(entries: &[Entry]) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let mut points: Vec<Vector3<f64>> = Vec::new();
    let mut normals: Vec<Vector3<f64>> = Vec::new();
    for (point_kind, raw_point, normal_kind, raw_normal, wobble) in entries {
        let previous = points.last().copied().unwrap_or_else(Vector3::zeros);
        let p = match point_kind {
            PointKind::Raw => Vector3::from(*raw_point),
            PointKind::Duplicate => previous,
            PointKind::Tiny => previous + Vector3::new(1e-9 * (1.0 + wobble), 0.0, 0.0),
            PointKind::Step => previous + Vector3::new(5e-4, 1e-4 * wobble, 0.0),
        };
        let along = p - previous;
        let n = match normal_kind {
            NormalKind::Raw => Vector3::from(*raw_normal),
            NormalKind::Up => Vector3::new(0.01 * wobble, 0.0, 1.0),
            NormalKind::AlongSegment => {
                along + Vector3::new(0.0, 0.0, 1e-3 * wobble * along.norm())
            }
            NormalKind::AtLimit => {
                let angle = (LIMIT_DEG + 1e-6 * wobble).to_radians();
                let e = along.try_normalize(0.0).unwrap_or_else(Vector3::x);
                let side = e
                    .cross(&Vector3::y())
                    .try_normalize(0.0)
                    .unwrap_or_else(Vector3::z);
                e * angle.cos() + side * angle.sin()
            }
            NormalKind::Antiparallel => -normals.last().copied().unwrap_or_else(Vector3::z),
            NormalKind::Scaled => Vector3::z() * if *wobble > 0.0 { 1e200 } else { 1e-200 },
        };
        points.push(p);
        normals.push(n);
    }
    (points, normals)
}

fn entry() -> impl Strategy<Value = Entry> {
    (
        point_kind(),
        prop::array::uniform3(value()),
        normal_kind(),
        prop::array::uniform3(value()),
        -1.0f64..1.0,
    )
}

proptest! {
    #![proptest_config(fuzz_config(300))]

    #[test]
    fn fuzz_path_csv_parser(
        lines in prop::collection::vec(line(), 0..12),
        bytes in prop::collection::vec(any::<u8>(), 0..200),
        count in 2usize..12,
        mutations in prop::collection::vec((0.0f64..1.0, any::<u8>(), prop::collection::vec(
            prop::sample::select(b",\"\n#e-.0123456789 naif\r\x00\xff".to_vec()), 0..4)), 0..4),
        queries in queries(),
    ) {
        let texts = [
            lines.join("\n"),
            String::from_utf8_lossy(&bytes).into_owned(),
            mutate(&valid_file(count), &mutations),
            format!("{}{}", valid_file(count), lines.join("\n")),
        ];
        for text in &texts {
            match DesiredPath::from_csv_str(text, "fuzz.csv") {
                Ok(path) => check(&path, &queries)?,
                Err(e) => prop_assert!(e.to_string().starts_with("fuzz.csv"), "{}", e),
            }
        }
        prop_assert!(DesiredPath::from_csv_str(&valid_file(count), "valid.csv").is_ok());
    }

    #[test]
    fn fuzz_desired_path_new(
        entries in prop::collection::vec(entry(), 0..14),
        queries in queries(),
    ) {
        let (points, normals) = build(&entries);
        if let Ok(path) = DesiredPath::new(points, normals) {
            check(&path, &queries)?;
        }
    }
}
