//! Result tables and their CSV form, written atomically: a reader never
//! sees a half-written file, and a failed run leaves either the previous
//! file or the complete partial result, never a truncated one.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// A table of samples: `time` first, then one column per name.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    pub names: Vec<String>,
    /// rows[i] = [time, values...]
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    pub fn new(names: Vec<String>) -> Table {
        Table { names, rows: Vec::new() }
    }

    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r[j + 1]).collect())
    }

    pub fn to_csv(&self, out: &mut impl Write) -> io::Result<()> {
        write!(out, "time")?;
        for n in &self.names {
            // Names with a comma or quote are quoted, as in RFC 4180.
            if n.contains([',', '"']) {
                write!(out, ",\"{}\"", n.replace('"', "\"\""))?;
            } else {
                write!(out, ",{n}")?;
            }
        }
        writeln!(out)?;
        for r in &self.rows {
            for (i, x) in r.iter().enumerate() {
                // `{:?}` is the shortest text that parses back to the same
                // f64, so no precision is lost between us and fmpy.
                if i > 0 {
                    write!(out, ",")?;
                }
                write!(out, "{x:?}")?;
            }
            writeln!(out)?;
        }
        Ok(())
    }

    /// Writes `path` via a temporary file in the same folder and a rename.
    pub fn write_csv_atomic(&self, path: &Path) -> io::Result<()> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let file_name = path
            .file_name()
            .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "no file name"))?;
        let tmp = dir.join(format!(".{}.tmp-{}", file_name.to_string_lossy(), std::process::id()));
        let result = (|| {
            let mut w = BufWriter::new(File::create(&tmp)?);
            self.to_csv(&mut w)?;
            w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
            fs::rename(&tmp, path)
        })();
        if result.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_roundtrips_exactly_and_is_atomic() {
        let t = Table {
            names: vec!["y".into(), "a,b".into()],
            rows: vec![vec![0.0, 0.1, 1e300], vec![0.1, 1.0 / 3.0, -2.5e-17]],
        };
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        t.write_csv_atomic(&p).unwrap();
        let text = fs::read_to_string(&p).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next().unwrap(), "time,y,\"a,b\"");
        let row: Vec<f64> = lines.nth(1).unwrap().split(',').map(|s| s.parse().unwrap()).collect();
        assert_eq!(row, t.rows[1], "bit-exact round trip");
        // Only the result file is left in the folder.
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
        // A folder that does not exist: error, nothing written.
        assert!(t.write_csv_atomic(&dir.path().join("no/such.csv")).is_err());
    }
}
