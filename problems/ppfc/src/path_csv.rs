//! Reading a desired path from CSV: `x,y,z,nx,ny,nz` per line (m, base frame), header optional.

use std::path::Path;

use nalgebra::Vector3;

use crate::error::PathError;
use crate::DesiredPath;

const COLUMNS: [&str; 6] = ["x", "y", "z", "nx", "ny", "nz"];

impl DesiredPath {
    /// Parses a path from CSV text. Blank lines and lines starting with `#` are skipped; a first
    /// line that is not numeric is taken as a header. `source_name` names the text in errors.
    ///
    /// # Errors
    /// [`PathError::Csv`] naming the line for a wrong column count or an unparsable number; then
    /// every error of [`DesiredPath::new`].
    ///
    /// # Example
    /// ```
    /// let text = "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n0.001,0,0,0,0,1\n";
    /// let path = ppfc::DesiredPath::from_csv_str(text, "example.csv")?;
    /// assert_eq!(path.segment_count(), 1);
    /// # Ok::<(), ppfc::PathError>(())
    /// ```
    pub fn from_csv_str(text: &str, source_name: &str) -> Result<Self, PathError> {
        let mut points = Vec::new();
        let mut normals = Vec::new();
        let mut seen_data = false;
        for (number, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let error = |message: String| PathError::Csv {
                source_name: source_name.to_owned(),
                line: number + 1,
                message,
            };
            if fields.len() != COLUMNS.len() {
                return Err(error(format!(
                    "expected 6 columns (x,y,z,nx,ny,nz), found {}",
                    fields.len()
                )));
            }
            let parsed: Result<Vec<f64>, usize> = fields
                .iter()
                .enumerate()
                .map(|(i, f)| f.parse::<f64>().map_err(|_| i))
                .collect();
            match parsed {
                Ok(values) => {
                    seen_data = true;
                    points.push(Vector3::new(values[0], values[1], values[2]));
                    normals.push(Vector3::new(values[3], values[4], values[5]));
                }
                Err(_) if !seen_data && points.is_empty() && is_header(&fields) => {}
                Err(column) => {
                    return Err(error(format!(
                        "column {} (`{}`): `{}` is not a number",
                        column + 1,
                        COLUMNS[column],
                        fields[column]
                    )))
                }
            }
        }
        DesiredPath::new(points, normals)
    }

    /// Reads a path CSV file (see [`DesiredPath::from_csv_str`]).
    ///
    /// # Errors
    /// [`PathError::Io`] when the file cannot be read, then as [`DesiredPath::from_csv_str`].
    pub fn from_csv_file(path: impl AsRef<Path>) -> Result<Self, PathError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| PathError::Io {
            path: path.to_owned(),
            message: e.to_string(),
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

fn is_header(fields: &[&str]) -> bool {
    fields.iter().all(|f| f.parse::<f64>().is_err())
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
            "p.csv, line 2: column 3 (`z`): `abc` is not a number"
        );
        let err = DesiredPath::from_csv_str("0,0,0,0,0,1\n0,0,inf,0,0,1\n", "p.csv").unwrap_err();
        assert!(matches!(
            err,
            PathError::NonFinite {
                index: 1,
                field: "z",
                ..
            }
        ));
        assert_eq!(
            DesiredPath::from_csv_str("", "empty.csv"),
            Err(PathError::TooFewPoints { found: 0 })
        );
        assert!(matches!(
            DesiredPath::from_csv_file("/nonexistent/path.csv"),
            Err(PathError::Io { .. })
        ));
    }
}
