//! Measured or exported profiles from CSV: columns `x, z` (both tracks alike) or
//! `x, z_left, z_right` [m], comma separated, x strictly increasing. A first line that is
//! not numeric is a header (e.g. `x_m,z_left_m,z_right_m`, what `trackdyn road --export`
//! writes); blank lines and lines starting with `#` are skipped. Errors name the CSV file,
//! line and column.

use crate::input::InputError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// `Profile(csv: "measured.csv")`: the path is relative to the road file's folder.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileSpec {
    pub csv: String,
}

/// The columns of a profile file.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileData {
    pub x_m: Vec<f64>,
    pub left_m: Vec<f64>,
    /// `None` for a two-column file.
    pub right_m: Option<Vec<f64>>,
}

/// Reads and checks a profile CSV.
pub fn read_csv(path: &Path) -> Result<ProfileData, InputError> {
    let text = std::fs::read_to_string(path).map_err(|error| InputError::Io {
        path: path.to_owned(),
        error,
    })?;
    parse_csv(&text, path)
}

/// Parses profile CSV text; `path` only names the source in errors.
pub fn parse_csv(text: &str, path: &Path) -> Result<ProfileData, InputError> {
    let err = |line: usize, col: usize, message: String| InputError::Syntax {
        path: path.to_owned(),
        line,
        col,
        message,
    };
    let mut columns: Option<usize> = None;
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let mut first = true;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        // Fields with their 1-based column in the line.
        let mut fields = Vec::new();
        let mut start = 0;
        for part in raw.split(',') {
            let lead = part.len() - part.trim_start().len();
            fields.push((part.trim(), start + lead + 1));
            start += part.len() + 1;
        }
        if first {
            first = false;
            if fields[0].0.parse::<f64>().is_err() {
                if !(2..=3).contains(&fields.len()) {
                    return Err(err(
                        line,
                        1,
                        format!(
                            "expected 2 columns (x, z) or 3 (x, z_left, z_right), the header has {}",
                            fields.len()
                        ),
                    ));
                }
                columns = Some(fields.len());
                continue;
            }
        }
        let ncol = *columns.get_or_insert(fields.len());
        if !(2..=3).contains(&ncol) {
            return Err(err(
                line,
                1,
                format!(
                    "expected 2 columns (x, z) or 3 (x, z_left, z_right), got {}",
                    fields.len()
                ),
            ));
        }
        if fields.len() != ncol {
            return Err(err(
                line,
                1,
                format!("expected {ncol} columns, got {}", fields.len()),
            ));
        }
        let mut row = Vec::with_capacity(ncol);
        for (f, col) in &fields {
            match f.parse::<f64>() {
                Ok(v) if v.is_finite() => row.push(v),
                Ok(v) => {
                    return Err(err(
                        line,
                        *col,
                        format!("expected a finite number, got {v}"),
                    ));
                }
                Err(_) => return Err(err(line, *col, format!("expected a number, got `{f}`"))),
            }
        }
        if let Some(prev) = rows.last()
            && row[0] <= prev[0]
        {
            return Err(err(
                line,
                fields[0].1,
                format!("x must increase strictly: {} after {}", row[0], prev[0]),
            ));
        }
        rows.push(row);
    }
    if rows.len() < 2 {
        return Err(InputError::invalid(
            path,
            "rows",
            format!("a profile needs at least 2 data rows, got {}", rows.len()),
        ));
    }
    let col = |j: usize| rows.iter().map(|r| r[j]).collect::<Vec<f64>>();
    Ok(ProfileData {
        x_m: col(0),
        left_m: col(1),
        right_m: (columns == Some(3)).then(|| col(2)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<ProfileData, InputError> {
        parse_csv(text, Path::new("p.csv"))
    }

    #[test]
    fn header_and_columns() {
        let p = parse("x_m,z_left_m,z_right_m\n0,0.1,0.2\n# note\n\n1.5, 0.3 ,0.4\n").unwrap();
        assert_eq!(p.x_m, vec![0.0, 1.5]);
        assert_eq!(p.left_m, vec![0.1, 0.3]);
        assert_eq!(p.right_m, Some(vec![0.2, 0.4]));
        let p = parse("0,1\n1,2\n2,3\n").unwrap();
        assert_eq!(p.right_m, None);
    }

    #[test]
    fn errors_name_line_and_column() {
        let e = parse("x,z\n0,0\n1,0\n1,0\n").unwrap_err().to_string();
        assert_eq!(e, "p.csv:4:1: x must increase strictly: 1 after 1");
        let e = parse("x,z\n0,0\n1, nan\n").unwrap_err().to_string();
        assert_eq!(e, "p.csv:3:4: expected a finite number, got NaN");
        let e = parse("0,0\n1,a\n").unwrap_err().to_string();
        assert_eq!(e, "p.csv:2:3: expected a number, got `a`");
        let e = parse("0,0,1\n1,0\n").unwrap_err().to_string();
        assert_eq!(e, "p.csv:2:1: expected 3 columns, got 2");
        let e = parse("x,z\n0,0\n").unwrap_err().to_string();
        assert!(e.contains("at least 2 data rows, got 1"), "{e}");
    }
}
