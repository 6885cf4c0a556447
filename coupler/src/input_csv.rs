//! Input signals from a CSV file (header `time,<input names>`), applied the
//! way fmpy's `Input` applies them, so that `hotpress sim` and
//! `fmpy.simulate_fmu` feed an FMU bit-identical values: linear
//! interpolation for continuous float inputs, hold-last-sample for discrete
//! ones, the value after a discontinuity (a repeated time) once the step
//! starts there, first/last value held outside the table.

use std::path::Path;

/// `math.isclose(a, b)` with Python's defaults (rel_tol 1e-9, abs_tol 0),
/// which is what fmpy compares times with.
pub fn isclose(a: f64, b: f64) -> bool {
    if a == b {
        return true;
    }
    if !a.is_finite() || !b.is_finite() {
        return false;
    }
    let diff = (a - b).abs();
    diff <= 1e-9 * b.abs() || diff <= 1e-9 * a.abs()
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum InputError {
    #[error("cannot read input CSV {path}: {message}")]
    Read { path: String, message: String },
    #[error("input CSV line {line}: {message}")]
    Format { line: usize, message: String },
}

#[derive(Debug, Clone, PartialEq)]
pub struct InputTable {
    pub names: Vec<String>,
    pub time: Vec<f64>,
    /// columns[j][i]: signal j at time[i].
    pub columns: Vec<Vec<f64>>,
}

impl InputTable {
    pub fn read(path: &Path) -> Result<InputTable, InputError> {
        let text = std::fs::read_to_string(path).map_err(|e| InputError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        InputTable::parse(&text)
    }

    pub fn parse(text: &str) -> Result<InputTable, InputError> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or(InputError::Format {
            line: 1,
            message: "empty file".into(),
        })?;
        let names: Vec<String> = header.split(',').map(|n| n.trim().trim_matches('"').to_string()).collect();
        if names.first().map(String::as_str) != Some("time") {
            return Err(InputError::Format {
                line: 1,
                message: format!("the first column must be `time`, found {:?}", names[0]),
            });
        }
        let mut time = Vec::new();
        let mut columns = vec![Vec::new(); names.len() - 1];
        for (i, line) in lines {
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != names.len() {
                return Err(InputError::Format {
                    line: i + 1,
                    message: format!("{} fields, the header has {}", fields.len(), names.len()),
                });
            }
            for (j, f) in fields.iter().enumerate() {
                let f = f.trim();
                let x = match f {
                    "true" => 1.0,
                    "false" => 0.0,
                    _ => f.parse::<f64>().map_err(|_| InputError::Format {
                        line: i + 1,
                        message: format!("column {:?}: {f:?} is not a number", names[j]),
                    })?,
                };
                if j == 0 {
                    if let Some(&last) = time.last() {
                        if x < last {
                            return Err(InputError::Format {
                                line: i + 1,
                                message: format!("time {x} is before the previous time {last}"),
                            });
                        }
                    }
                    time.push(x);
                } else {
                    columns[j - 1].push(x);
                }
            }
        }
        if time.is_empty() {
            return Err(InputError::Format {
                line: 2,
                message: "no data rows".into(),
            });
        }
        Ok(InputTable {
            names: names[1..].to_vec(),
            time,
            columns,
        })
    }

    pub fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Times where the signals jump: repeated time stamps, and (for the
    /// discrete columns given) changes of value. Sorted, with +inf last.
    pub fn events(&self, discrete_columns: &[usize]) -> Vec<f64> {
        let mut ev = vec![f64::INFINITY];
        let t = &self.time;
        if t.len() >= 2 {
            for i in 0..t.len() - 1 {
                if t[i + 1] == t[i] {
                    ev.push(t[i]);
                }
            }
            for &j in discrete_columns {
                let y = &self.columns[j];
                for i in 0..y.len() - 1 {
                    if y[i + 1] != y[i] {
                        ev.push(t[i + 1]);
                    }
                }
            }
        }
        ev.sort_by(f64::total_cmp);
        ev.dedup();
        ev
    }

    /// The first event strictly after `time` (fmpy's Input.nextEvent).
    pub fn next_event(events: &[f64], time: f64) -> f64 {
        events
            .iter()
            .copied()
            .find(|&e| e > time && !isclose(e, time))
            .unwrap_or(f64::INFINITY)
    }

    /// Column `j` at `time` (fmpy's Input.interpolate).
    pub fn value(&self, j: usize, time: f64, discrete: bool, after_event: bool) -> f64 {
        let t = &self.time;
        let table = &self.columns[j];
        let n = t.len();
        if n < 2 {
            return table[0];
        }
        // np.searchsorted(t, time), side='left'.
        let mut i0 = t.partition_point(|&x| x < time);
        if i0 == 0 {
            return table[0];
        }
        if i0 == n {
            return table[n - 1];
        }
        if discrete {
            let mut i = i0 - 1;
            if after_event {
                while i + 1 < n && (t[i + 1] < time || isclose(time, t[i + 1])) {
                    i += 1;
                }
            }
            return table[i];
        }
        if isclose(time, t[i0]) && i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
            if after_event {
                while i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
                    i0 += 1;
                }
            }
            return table[i0];
        }
        let (a, b) = (i0 - 1, i0);
        let (t0, t1) = (t[a], t[b]);
        // Same operations in the same order as fmpy, for identical rounding.
        let w0 = (t1 - time) / (t1 - t0);
        let w1 = 1.0 - w0;
        w0 * table[a] + w1 * table[b]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = "time,u,s\n0,0,0\n1,10,1\n1,20,2\n2,0,2\n";

    #[test]
    fn parses_and_interpolates_like_fmpy() {
        let t = InputTable::parse(CSV).unwrap();
        assert_eq!(t.names, vec!["u", "s"]);
        assert_eq!(t.value(0, -1.0, false, true), 0.0, "hold first");
        assert_eq!(t.value(0, 0.25, false, true), 2.5);
        assert_eq!(t.value(0, 1.0, false, false), 10.0, "before the jump");
        assert_eq!(t.value(0, 1.0, false, true), 20.0, "after the jump");
        assert_eq!(t.value(0, 1.5, false, true), 10.0);
        assert_eq!(t.value(0, 5.0, false, true), 0.0, "hold last");
        assert_eq!(t.value(1, 0.5, true, true), 0.0, "discrete holds");
        assert_eq!(t.value(1, 1.0, true, true), 2.0);
        assert_eq!(t.value(1, 1.0, true, false), 0.0);
        assert_eq!(t.events(&[1]), vec![1.0, f64::INFINITY]);
        assert_eq!(InputTable::next_event(&t.events(&[]), 0.5), 1.0);
        assert_eq!(InputTable::next_event(&t.events(&[]), 1.0), f64::INFINITY);
    }

    #[test]
    fn rejects_bad_files() {
        assert!(InputTable::parse("").is_err());
        assert!(matches!(InputTable::parse("t,u\n0,1\n"), Err(InputError::Format { line: 1, .. })));
        assert!(matches!(
            InputTable::parse("time,u\n0,1\n1\n"),
            Err(InputError::Format { line: 3, .. })
        ));
        assert!(matches!(
            InputTable::parse("time,u\n1,1\n0,1\n"),
            Err(InputError::Format { line: 3, .. })
        ));
        assert!(matches!(
            InputTable::parse("time,u\n0,x\n"),
            Err(InputError::Format { line: 2, .. })
        ));
        assert!(InputTable::parse("time,u\n").is_err());
    }

    #[test]
    fn isclose_matches_python() {
        assert!(isclose(1.0, 1.0 + 1e-10));
        assert!(!isclose(1.0, 1.0 + 1e-8));
        assert!(!isclose(0.0, 1e-300));
        assert!(isclose(0.30000000000000004, 0.3));
    }
}
