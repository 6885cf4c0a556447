//! Reader for LIGGGHTS/LAMMPS text dumps: `dump custom` (per atom) and
//! `dump local` (per contact). Each frame is a timestep with named columns.

use crate::error::{Error, Result};

/// One frame of a dump: `ITEM: ATOMS ...` or `ITEM: ENTRIES ...` rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub timestep: u64,
    /// Box bounds (lo, hi) per axis.
    pub bounds: Vec<(f64, f64)>,
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Frame {
    /// The values of one column, by name (e.g. `x`, `f_Temp[0]`, `c_cpl[4]`).
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        let j = self.columns.iter().position(|c| c == name).ok_or_else(|| Error::Parse {
            file: "dump".into(),
            message: format!("no column '{name}' (columns: {})", self.columns.join(" ")),
        })?;
        Ok(self.rows.iter().map(|r| r[j]).collect())
    }

    /// Rows sorted by the first column (atom id), for per-atom dumps.
    pub fn sorted_by_first(&self) -> Frame {
        let mut f = self.clone();
        f.rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
        f
    }
}

fn err(file: &str, line: usize, message: impl Into<String>) -> Error {
    Error::Parse {
        file: file.into(),
        message: format!("line {}: {}", line + 1, message.into()),
    }
}

/// Parses every frame of a dump text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Vec<Frame>> {
    let lines: Vec<&str> = text.lines().collect();
    let mut frames = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim().is_empty() {
            i += 1;
            continue;
        }
        if lines[i].trim() != "ITEM: TIMESTEP" {
            return Err(err(file, i, format!("expected 'ITEM: TIMESTEP', found '{}'", lines[i])));
        }
        let get = |k: usize| lines.get(k).copied().ok_or_else(|| err(file, k, "unexpected end of dump"));
        let timestep = get(i + 1)?
            .trim()
            .parse::<u64>()
            .map_err(|e| err(file, i + 1, format!("timestep: {e}")))?;
        let count_head = get(i + 2)?.trim();
        if count_head != "ITEM: NUMBER OF ATOMS" && count_head != "ITEM: NUMBER OF ENTRIES" {
            return Err(err(
                file,
                i + 2,
                format!("expected 'ITEM: NUMBER OF ATOMS|ENTRIES', found '{count_head}'"),
            ));
        }
        let n = get(i + 3)?
            .trim()
            .parse::<usize>()
            .map_err(|e| err(file, i + 3, format!("count: {e}")))?;
        if !get(i + 4)?.starts_with("ITEM: BOX BOUNDS") {
            return Err(err(file, i + 4, "expected 'ITEM: BOX BOUNDS'"));
        }
        let mut bounds = Vec::with_capacity(3);
        for k in 0..3 {
            let l = get(i + 5 + k)?;
            let v: Vec<f64> = l
                .split_whitespace()
                .map(|s| s.parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|e| err(file, i + 5 + k, format!("box bounds: {e}")))?;
            if v.len() < 2 {
                return Err(err(file, i + 5 + k, "box bounds need lo and hi"));
            }
            bounds.push((v[0], v[1]));
        }
        let head = get(i + 8)?;
        let columns: Vec<String> = match head.strip_prefix("ITEM: ATOMS").or_else(|| head.strip_prefix("ITEM: ENTRIES")) {
            Some(rest) => rest.split_whitespace().map(String::from).collect(),
            None => {
                return Err(err(
                    file,
                    i + 8,
                    format!("expected 'ITEM: ATOMS|ENTRIES <columns>', found '{head}'"),
                ))
            }
        };
        let mut rows = Vec::with_capacity(n);
        for k in 0..n {
            let l = get(i + 9 + k)?;
            let v: Vec<f64> = l
                .split_whitespace()
                .map(parse_value)
                .collect::<std::result::Result<_, _>>()
                .map_err(|e| err(file, i + 9 + k, e))?;
            if v.len() != columns.len() {
                return Err(err(file, i + 9 + k, format!("{} values for {} columns", v.len(), columns.len())));
            }
            rows.push(v);
        }
        frames.push(Frame {
            timestep,
            bounds,
            columns,
            rows,
        });
        i += 9 + n;
    }
    Ok(frames)
}

/// LAMMPS prints non-finite values as `nan`, `inf`, `-nan`.
fn parse_value(s: &str) -> std::result::Result<f64, String> {
    match s {
        "nan" | "-nan" => Ok(f64::NAN),
        "inf" => Ok(f64::INFINITY),
        "-inf" => Ok(f64::NEG_INFINITY),
        _ => s.parse::<f64>().map_err(|e| format!("value '{s}': {e}")),
    }
}

/// Reads a dump file and returns its last frame.
pub fn read_last(path: &std::path::Path) -> Result<Frame> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::Parse {
        file: name.clone(),
        message: e.to_string(),
    })?;
    parse(&text, &name)?.pop().ok_or(Error::Parse {
        file: name,
        message: "no frame".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_input_names_the_line() {
        let e = parse("ITEM: TIMESTEP\nx\n", "d").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
        let e = parse(
            "ITEM: TIMESTEP\n1\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id x\n1\n",
            "d",
        )
        .unwrap_err();
        assert!(e.to_string().contains("1 values for 2 columns"), "{e}");
    }
}
