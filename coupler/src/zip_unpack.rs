//! Unpacking an .fmu (a zip archive) into a private temporary folder.
//!
//! An FMU is untrusted input: its archive may name entries outside the
//! extraction folder (`../x`, `/etc/x`: "zip slip") or expand to far more
//! than it weighs (a zip bomb). Every entry name is checked before anything
//! is written, and the bytes actually inflated (not the sizes the archive
//! claims) are counted against the limits.

use std::fs::{self, File};
use std::io::{self, Read, Write};
use std::path::{Component, Path, PathBuf};

use tempfile::TempDir;

/// Limits on what an archive may expand to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnpackLimits {
    /// Total inflated bytes over all entries.
    pub max_total_bytes: u64,
    /// Number of entries (files and folders).
    pub max_entries: usize,
}

impl Default for UnpackLimits {
    fn default() -> Self {
        // 1 GiB is far above any real FMU we know of (the largest are a few
        // hundred MB of resources) and far below what fills a disk.
        UnpackLimits {
            max_total_bytes: 1 << 30,
            max_entries: 100_000,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum UnpackError {
    #[error("cannot open FMU {path}: {source}")]
    Open { path: PathBuf, source: io::Error },
    #[error("{path} is not a valid zip archive: {source}")]
    Zip { path: PathBuf, source: zip::result::ZipError },
    #[error("FMU archive entry {name:?} has an unsafe path ({why}); refusing to unpack")]
    UnsafePath { name: String, why: &'static str },
    #[error("FMU archive has {count} entries, more than the limit of {limit}")]
    TooManyEntries { count: usize, limit: usize },
    #[error("FMU archive expands to more than {limit} bytes (limit reached in entry {name:?})")]
    TooLarge { name: String, limit: u64 },
    #[error("cannot unpack FMU entry {name:?}: {source}")]
    Io { name: String, source: io::Error },
    #[error("cannot create a temporary folder for the FMU: {0}")]
    TempDir(io::Error),
    #[error("FMU cache {path}: {why}")]
    Cache { path: PathBuf, why: String },
}

/// Checks one archive entry name and returns the relative path it may be
/// written to. Rejects absolute paths, drive prefixes, `..`, and
/// backslashes (which some unzip tools treat as separators).
pub fn safe_relative_path(name: &str) -> Result<PathBuf, UnpackError> {
    let unsafe_path = |why| UnpackError::UnsafePath {
        name: name.to_string(),
        why,
    };
    if name.contains('\\') {
        return Err(unsafe_path("contains a backslash"));
    }
    if name.contains('\0') {
        return Err(unsafe_path("contains a NUL byte"));
    }
    if name.starts_with('/') {
        return Err(unsafe_path("absolute path"));
    }
    let mut out = PathBuf::new();
    for component in Path::new(name).components() {
        match component {
            Component::Normal(part) => out.push(part),
            Component::CurDir => {}
            Component::ParentDir => return Err(unsafe_path("contains '..'")),
            Component::RootDir | Component::Prefix(_) => return Err(unsafe_path("absolute path")),
        }
    }
    if out.as_os_str().is_empty() {
        return Err(unsafe_path("empty name"));
    }
    Ok(out)
}

/// One file written by [`unpack_into`]: its relative path, its size and the
/// CRC-32 the archive records for it (checked by the zip reader on the way out).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnpackedFile {
    pub rel: PathBuf,
    pub size: u64,
    pub crc32: u32,
}

/// Unpacks `fmu` into a new temporary folder, which is removed when the
/// returned `TempDir` drops (also when this function fails part-way).
pub fn unpack(fmu: &Path, limits: UnpackLimits) -> Result<TempDir, UnpackError> {
    let dir = tempfile::Builder::new()
        .prefix("hotpress-fmu-")
        .tempdir()
        .map_err(UnpackError::TempDir)?;
    unpack_into(fmu, limits, dir.path())?;
    Ok(dir)
}

/// Unpacks `fmu` into the existing, empty folder `dir`; returns the files written.
pub fn unpack_into(fmu: &Path, limits: UnpackLimits, dir: &Path) -> Result<Vec<UnpackedFile>, UnpackError> {
    let file = File::open(fmu).map_err(|source| UnpackError::Open {
        path: fmu.to_path_buf(),
        source,
    })?;
    let mut archive = zip::ZipArchive::new(file).map_err(|source| UnpackError::Zip {
        path: fmu.to_path_buf(),
        source,
    })?;
    if archive.len() > limits.max_entries {
        return Err(UnpackError::TooManyEntries {
            count: archive.len(),
            limit: limits.max_entries,
        });
    }
    // Check every name first, so that a hostile archive writes nothing.
    let mut targets = Vec::with_capacity(archive.len());
    for i in 0..archive.len() {
        let entry = archive.by_index_raw(i).map_err(|source| UnpackError::Zip {
            path: fmu.to_path_buf(),
            source,
        })?;
        let rel = safe_relative_path(entry.name())?;
        targets.push((rel, entry.is_dir(), entry.crc32()));
    }

    let mut written = Vec::with_capacity(targets.len());
    let mut total: u64 = 0;
    for (i, (rel, is_dir, crc32)) in targets.into_iter().enumerate() {
        let name = rel.display().to_string();
        let io_err = |source| UnpackError::Io {
            name: name.clone(),
            source,
        };
        let target = dir.join(&rel);
        if is_dir {
            fs::create_dir_all(&target).map_err(io_err)?;
            continue;
        }
        if let Some(parent) = target.parent() {
            fs::create_dir_all(parent).map_err(io_err)?;
        }
        let mut entry = archive.by_index(i).map_err(|source| UnpackError::Zip {
            path: fmu.to_path_buf(),
            source,
        })?;
        let mut out = File::create(&target).map_err(io_err)?;
        // Read at most one byte past the remaining budget: if that byte
        // arrives, the archive is over the limit.
        let budget = limits.max_total_bytes - total;
        let mut limited = (&mut entry).take(budget + 1);
        let mut buf = vec![0u8; 256 * 1024];
        let start = total;
        loop {
            let n = limited.read(&mut buf).map_err(io_err)?;
            if n == 0 {
                break;
            }
            total += n as u64;
            if total > limits.max_total_bytes {
                return Err(UnpackError::TooLarge {
                    name,
                    limit: limits.max_total_bytes,
                });
            }
            out.write_all(&buf[..n]).map_err(io_err)?;
        }
        written.push(UnpackedFile {
            rel,
            size: total - start,
            crc32,
        });
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;
    use zip::write::SimpleFileOptions;

    fn write_zip(path: &Path, entries: &[(&str, &[u8])], method: zip::CompressionMethod) {
        let mut w = zip::ZipWriter::new(Cursor::new(Vec::new()));
        let opts = SimpleFileOptions::default().compression_method(method);
        for (name, data) in entries {
            w.start_file(*name, opts).unwrap();
            w.write_all(data).unwrap();
        }
        let bytes = w.finish().unwrap().into_inner();
        fs::write(path, bytes).unwrap();
    }

    #[test]
    fn unpacks_a_plain_archive() {
        let t = TempDir::new().unwrap();
        let p = t.path().join("a.fmu");
        write_zip(
            &p,
            &[("modelDescription.xml", b"<x/>"), ("resources/r.txt", b"abc")],
            zip::CompressionMethod::Deflated,
        );
        let dir = unpack(&p, UnpackLimits::default()).unwrap();
        assert_eq!(fs::read(dir.path().join("resources/r.txt")).unwrap(), b"abc");
        let kept = dir.path().to_path_buf();
        drop(dir);
        assert!(!kept.exists(), "temp folder must be removed on drop");
    }

    #[test]
    fn rejects_zip_slip_and_writes_nothing() {
        let t = TempDir::new().unwrap();
        let p = t.path().join("slip.fmu");
        write_zip(
            &p,
            &[("modelDescription.xml", b"<x/>"), ("../../escaped.txt", b"pwned")],
            zip::CompressionMethod::Stored,
        );
        let err = unpack(&p, UnpackLimits::default()).unwrap_err();
        assert!(
            matches!(err, UnpackError::UnsafePath { ref name, .. } if name == "../../escaped.txt"),
            "{err}"
        );
        assert!(!t.path().join("escaped.txt").exists());
        assert!(err.to_string().contains(".."), "{err}");
    }

    #[test]
    fn rejects_absolute_paths() {
        for name in ["/tmp/abs.txt", "a\\..\\b", "x/../../y"] {
            assert!(matches!(safe_relative_path(name), Err(UnpackError::UnsafePath { .. })), "{name}");
        }
        let t = TempDir::new().unwrap();
        let p = t.path().join("abs.fmu");
        write_zip(&p, &[("/tmp/hotpress-abs-test.txt", b"x")], zip::CompressionMethod::Stored);
        let err = unpack(&p, UnpackLimits::default()).unwrap_err();
        assert!(err.to_string().contains("absolute"), "{err}");
        assert_eq!(
            safe_relative_path("./binaries/linux64/a.so").unwrap(),
            PathBuf::from("binaries/linux64/a.so")
        );
    }

    #[test]
    fn rejects_a_zip_bomb_by_inflated_size() {
        let t = TempDir::new().unwrap();
        let p = t.path().join("bomb.fmu");
        // 8 MiB of zeros deflates to a few KiB.
        let zeros = vec![0u8; 8 << 20];
        write_zip(&p, &[("big.bin", &zeros)], zip::CompressionMethod::Deflated);
        assert!(fs::metadata(&p).unwrap().len() < 100_000);
        let limits = UnpackLimits {
            max_total_bytes: 1 << 20,
            max_entries: 10,
        };
        let err = unpack(&p, limits).unwrap_err();
        assert!(matches!(err, UnpackError::TooLarge { .. }), "{err}");
        // The same archive passes under the default limit.
        assert!(unpack(&p, UnpackLimits::default()).is_ok());
    }

    #[test]
    fn rejects_too_many_entries() {
        let t = TempDir::new().unwrap();
        let p = t.path().join("many.fmu");
        let names: Vec<String> = (0..20).map(|i| format!("f{i}")).collect();
        let entries: Vec<(&str, &[u8])> = names.iter().map(|n| (n.as_str(), &b""[..])).collect();
        write_zip(&p, &entries, zip::CompressionMethod::Stored);
        let limits = UnpackLimits {
            max_total_bytes: 1 << 20,
            max_entries: 10,
        };
        assert!(matches!(
            unpack(&p, limits),
            Err(UnpackError::TooManyEntries { count: 20, limit: 10 })
        ));
    }

    #[test]
    fn rejects_a_file_that_is_not_a_zip() {
        let t = TempDir::new().unwrap();
        let p = t.path().join("not.fmu");
        fs::write(&p, b"this is not a zip").unwrap();
        assert!(matches!(unpack(&p, UnpackLimits::default()), Err(UnpackError::Zip { .. })));
    }
}
