//! Reading a desired path from CSV: `x,y,z,nx,ny,nz` per line (m, base frame), header optional.

use std::path::Path;

use nalgebra::Vector3;

use crate::error::PathError;
use crate::path::PathValidation;
use crate::DesiredPath;

/// Largest path CSV file read (bytes): 256 MiB, twice what 10⁶ points (the default
/// [`crate::PathValidation::max_points`]) take at 12 significant digits per value.
pub const MAX_CSV_BYTES: u64 = 256 * 1024 * 1024;

const COLUMNS: [&str; 6] = ["x", "y", "z", "nx", "ny", "nz"];

impl DesiredPath {
    /// Parses a path from CSV text and validates it with [`PathValidation::default`] (see
    /// [`DesiredPath::from_csv_str_with_options`]).
    ///
    /// # Errors
    /// As [`DesiredPath::from_csv_str_with_options`].
    ///
    /// # Example
    /// ```
    /// let text = "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n0.001,0,0,0,0,1\n";
    /// let path = ppfc_ocp::DesiredPath::from_csv_str(text, "example.csv")?;
    /// assert_eq!(path.segment_count(), 1);
    /// # Ok::<(), ppfc_ocp::PathError>(())
    /// ```
    pub fn from_csv_str(text: &str, source_name: &str) -> Result<Self, PathError> {
        Self::from_csv_str_with_options(text, source_name, &PathValidation::default())
    }

    /// Parses a path from CSV text, `x,y,z,nx,ny,nz` per line (positions in m, base frame;
    /// normals of any length in (1e-9, 1e9)), and validates it with `validation`.
    /// `source_name` names the text in errors.
    ///
    /// Blank lines and lines starting with `#` are skipped, as is a leading byte-order mark. Only
    /// the first other line may be a header, and only if every one of its six fields is a name
    /// (contains a letter and is not a number such as `nan`). A field may be wrapped in one pair
    /// of double quotes (`"0.1"`), which are removed.
    ///
    /// # Errors
    /// [`PathError::InvalidValidation`] if `validation` is out of range;
    /// [`PathError::Csv`] naming the line and column for a wrong column count or an unparsable
    /// number; [`PathError::CsvValue`] naming the line (and, inside, the point and field) for
    /// more than [`PathValidation::max_points`] points or any value error of
    /// [`DesiredPath::with_options`]; [`PathError::CsvTooFewPoints`] when fewer than two
    /// distinct points remain.
    pub fn from_csv_str_with_options(
        text: &str,
        source_name: &str,
        validation: &PathValidation,
    ) -> Result<Self, PathError> {
        validation.validate()?;
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut points = Vec::new();
        let mut normals = Vec::new();
        // The 1-based line of each point.
        let mut lines = Vec::new();
        let mut first = true;
        let mut content = text
            .lines()
            .enumerate()
            .map(|(number, line)| (number + 1, line.trim()))
            .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'));
        while let Some((line, text_line)) = content.next() {
            let is_first = std::mem::replace(&mut first, false);
            let error = |message: String| PathError::Csv {
                source_name: source_name.to_owned(),
                line,
                message,
            };
            let fields: Vec<&str> = text_line.split(',').map(unquote).collect();
            if fields.len() != COLUMNS.len() {
                return Err(error(format!(
                    "expected 6 columns (x,y,z,nx,ny,nz), found {}",
                    fields.len()
                )));
            }
            if is_first && is_header(&fields) {
                continue;
            }
            if points.len() == validation.max_points {
                return Err(PathError::CsvValue {
                    source_name: source_name.to_owned(),
                    line,
                    error: Box::new(PathError::TooManyPoints {
                        found: points.len() + 1 + content.count(),
                        limit: validation.max_points,
                    }),
                });
            }
            let mut values = [0.0; 6];
            for (column, (value, field)) in values.iter_mut().zip(&fields).enumerate() {
                *value = field
                    .parse::<f64>()
                    .map_err(|_| error(not_a_number(column, field, is_first)))?;
            }
            points.push(Vector3::new(values[0], values[1], values[2]));
            normals.push(Vector3::new(values[3], values[4], values[5]));
            lines.push(line);
        }
        let data_lines = points.len();
        DesiredPath::with_options(points, normals, validation).map_err(|e| match e {
            PathError::TooFewPoints { found } => PathError::CsvTooFewPoints {
                source_name: source_name.to_owned(),
                data_lines,
                distinct: found,
            },
            other => match point_index(&other) {
                Some(index) => PathError::CsvValue {
                    source_name: source_name.to_owned(),
                    line: lines[index],
                    error: Box::new(other),
                },
                None => other,
            },
        })
    }

    /// Reads a path CSV file (see [`DesiredPath::from_csv_str`]).
    ///
    /// # Errors
    /// [`PathError::Io`] when the file cannot be read, is not a regular file (a device, a FIFO)
    /// or is larger than [`MAX_CSV_BYTES`] (never read beyond it), then as
    /// [`DesiredPath::from_csv_str`].
    pub fn from_csv_file(path: impl AsRef<Path>) -> Result<Self, PathError> {
        let path = path.as_ref();
        let text =
            mpc_core::read_bounded_text(path, MAX_CSV_BYTES, "path CSV file").map_err(|e| {
                PathError::Io {
                    path: path.to_owned(),
                    message: e.to_string(),
                }
            })?;
        Self::from_csv_str(&text, &path.display().to_string())
    }

    /// Writes the path as CSV with a header (the format [`DesiredPath::from_csv_str`] reads).
    pub fn to_csv_string(&self) -> String {
        let mut text = String::from("x,y,z,nx,ny,nz\n");
        for (p, n) in self.points().iter().zip(self.normals()) {
            text.push_str(&format!(
                "{:.12e},{:.12e},{:.12e},{:.12e},{:.12e},{:.12e}\n",
                p.x, p.y, p.z, n.x, n.y, n.z
            ));
        }
        text
    }
}

/// The field without surrounding blanks and one pair of surrounding double quotes.
fn unquote(field: &str) -> &str {
    let field = field.trim();
    field
        .strip_prefix('"')
        .and_then(|f| f.strip_suffix('"'))
        .map_or(field, str::trim)
}

/// Whether a line's fields are column names: each contains a letter and is not a number.
fn is_header(fields: &[&str]) -> bool {
    fields
        .iter()
        .all(|f| f.chars().any(char::is_alphabetic) && f.parse::<f64>().is_err())
}

/// The message for a field that does not parse, saying what would be valid.
fn not_a_number(column: usize, field: &str, first_line: bool) -> String {
    let unit = if column < 3 { "m" } else { "any length" };
    let found = if field.is_empty() {
        "is empty".to_owned()
    } else {
        format!("`{field}` is not a number")
    };
    let header = if first_line {
        "; a header must name all 6 columns, e.g. x,y,z,nx,ny,nz"
    } else {
        "; only the first line may be a header"
    };
    format!(
        "column {} (`{}`) {found}: expected a decimal number such as 0.0125 ({unit}){header}",
        column + 1,
        COLUMNS[column],
    )
}

/// The 0-based point index a validation error names first, if any.
fn point_index(error: &PathError) -> Option<usize> {
    match error {
        PathError::NonFinite { index, .. }
        | PathError::CoordinateOutOfRange { index, .. }
        | PathError::ZeroNormal { index, .. }
        | PathError::NormalTooLong { index, .. }
        | PathError::AntiparallelNormals { index, .. }
        | PathError::NormalNearSegment { index, .. }
        | PathError::InterpolatedNormalNearSegment { index, .. } => Some(*index),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let text = "0,0,0,0,0,2\n0.001,0,0,0,0,1\n# comment\n\n0.002,0.001,0,0,0.1,1\n";
        let path = DesiredPath::from_csv_str(text, "t.csv").unwrap();
        let again = DesiredPath::from_csv_str(&path.to_csv_string(), "again.csv").unwrap();
        assert_eq!(path.segment_count(), 2);
        for (a, b) in path.points().iter().zip(again.points()) {
            assert!((a - b).norm() < 1e-15);
        }
    }

    #[test]
    fn errors_name_the_line_and_column() {
        let err =
            DesiredPath::from_csv_str("x,y,z,nx,ny,nz\n0,0,0,0,0,1\n1,2,3\n", "p.csv").unwrap_err();
        assert_eq!(
            err.to_string(),
            "p.csv, line 3: expected 6 columns (x,y,z,nx,ny,nz), found 3"
        );
        let err = DesiredPath::from_csv_str("0,0,0,0,0,1\n1,2,abc,0,0,1\n", "p.csv").unwrap_err();
        assert_eq!(
            err.to_string(),
            "p.csv, line 2: column 3 (`z`) `abc` is not a number: expected a decimal number such \
             as 0.0125 (m); only the first line may be a header"
        );
        let err = DesiredPath::from_csv_str("0,0,0,0,0,1\n0,0,inf,0,0,1\n", "p.csv").unwrap_err();
        let PathError::CsvValue { line, error, .. } = &err else {
            panic!("{err:?}");
        };
        assert_eq!(*line, 2);
        assert!(matches!(
            **error,
            PathError::NonFinite {
                index: 1,
                field: "z",
                ..
            }
        ));
        assert_eq!(
            DesiredPath::from_csv_str("", "empty.csv"),
            Err(PathError::CsvTooFewPoints {
                source_name: "empty.csv".to_owned(),
                data_lines: 0,
                distinct: 0
            })
        );
        assert!(matches!(
            DesiredPath::from_csv_file("/nonexistent/path.csv"),
            Err(PathError::Io { .. })
        ));
    }

    #[test]
    fn value_errors_name_the_line_of_the_point() {
        // Point 3 is on line 7 (a header, a comment and a blank line come first).
        let text = "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n# c\n0.001,0,0,0,0,1\n\n0.002,0,0,0,0,1\n\
                    0.003,0,0,0,0,0\n";
        let err = DesiredPath::from_csv_str(text, "p.csv").unwrap_err();
        assert_eq!(
            err.to_string(),
            "p.csv, line 7: path point 3: the normal has length 0e0, too short to give a \
             direction (nx,ny,nz must have a length of at least 1e-9)"
        );
        let text = "0,0,0,0,0,1\n0.001,0,0,0,0,1\n0.002,0,0,0,0,-1\n";
        assert!(DesiredPath::from_csv_str(text, "p.csv")
            .unwrap_err()
            .to_string()
            .starts_with("p.csv, line 2: path points 1 and 2: normals are antiparallel"));
        let text = "0,0,0,0,0,1\n0.001,0,0,1,0,0.01\n";
        let err = DesiredPath::from_csv_str(text, "p.csv").unwrap_err();
        assert!(
            err.to_string().starts_with(
                "p.csv, line 2: path point 1: the normal is 0.573° from the line of segment 0; \
                 it must be at least 60° from the adjacent segments"
            ),
            "{err}"
        );
        let err = DesiredPath::from_csv_str("0,0,0,0,0,1\n0,0,0,0,0,1\n", "two.csv").unwrap_err();
        assert_eq!(
            err.to_string(),
            "two.csv: a desired path needs at least two distinct points, got 1 from 2 data \
             line(s) (one point `x,y,z,nx,ny,nz` per line, m)"
        );
    }

    #[test]
    fn quoted_numbers_are_read_and_only_the_first_line_is_a_header() {
        let text =
            "\u{feff}\"x\",\"y\",\"z\",\"nx\",\"ny\",\"nz\"\n\"0\",\"0\",\"0\",\"0\",\"0\",\"1\"\n\
                    \"0.001\", \"0\" ,0,0,0,1\n";
        let path = DesiredPath::from_csv_str(text, "q.csv").unwrap();
        assert_eq!(path.segment_count(), 1);
        assert_eq!(path.points()[1], Vector3::new(0.001, 0.0, 0.0));
        // A second header-like line is an error on its line, not a header.
        let err =
            DesiredPath::from_csv_str("x,y,z,nx,ny,nz\nx,y,z,nx,ny,nz\n", "h.csv").unwrap_err();
        assert!(matches!(err, PathError::Csv { line: 2, .. }), "{err:?}");
        // A first line that is neither numbers nor names.
        let err = DesiredPath::from_csv_str("x,y,z,nx,ny,\n", "h.csv").unwrap_err();
        assert_eq!(
            err.to_string(),
            "h.csv, line 1: column 1 (`x`) `x` is not a number: expected a decimal number such as \
             0.0125 (m); a header must name all 6 columns, e.g. x,y,z,nx,ny,nz"
        );
    }

    #[test]
    fn the_point_limit_names_the_line_and_the_count() {
        let validation = PathValidation {
            max_points: 2,
            ..PathValidation::default()
        };
        let text =
            "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n0.001,0,0,0,0,1\n0.002,0,0,0,0,1\n#\n0.003,0,0,0,0,1\n";
        let err = DesiredPath::from_csv_str_with_options(text, "big.csv", &validation).unwrap_err();
        assert_eq!(
            err.to_string(),
            "big.csv, line 4: the path has 4 points, more than the 2 allowed \
             (PathValidation::max_points)"
        );
    }
}
