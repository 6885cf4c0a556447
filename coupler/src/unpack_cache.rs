//! A content-addressed cache of unpacked FMUs: an archive is unpacked once,
//! into `ROOT/<sha-256 of the archive>/`, and later loads (in this process
//! or another) use that folder instead of inflating the archive again.
//!
//! - Addressed by content: the folder name is the SHA-256 of the archive's
//!   bytes, so a rebuilt FMU gets a new entry and never meets a stale one.
//!   Hashing an 8.8 MB archive costs milliseconds, so the hash is memoised
//!   per file under `ROOT/by-file/`, keyed by the archive's path, device,
//!   inode, size, mtime and ctime (ctime cannot be set from user space: any
//!   write to the archive changes it, so a memo never outlives the content
//!   it was computed from).
//! - Safe against concurrent runs: an entry is unpacked into a private
//!   staging folder (`ROOT/.staging-*`) and renamed into place, atomically;
//!   when two runs race, one rename wins and the other run checks and uses
//!   the winner's entry. A reader never sees a half-written entry.
//! - Partial or stale entries detected: the manifest (`.hotpress-manifest`,
//!   written last) names every file with its size, mtime and SHA-256; an entry whose
//!   manifest is missing, names another hash, or disagrees with a file on
//!   disk (deleted, truncated, rewritten) is moved aside and unpacked anew.
//! - Untrusted archives: unpacking is `zip_unpack::unpack_into`, with its
//!   path checks and size limits. The root must belong to this user and not
//!   be writable by group or others (it holds code that will be loaded).
//!
//! - Files known by content: the manifest's SHA-256 of each file lets the
//!   importer load one copy of a binary that two archives both carry (the
//!   hotpress chain and rod FMUs ship the same library): `fmu.rs`.
//!
//! FMUs must not write to their unpacked folder (FMI 3.0 sec. 2.5; FMI 2.0
//! treats resources as read-only input): one entry serves every instance.

use std::collections::HashMap;
use std::fs::{self, File};
use std::io::{self, Read, Write};
use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use sha2::{Digest, Sha256};

use crate::zip_unpack::{self, UnpackError, UnpackLimits};

/// The manifest file inside an entry (written last).
pub const MANIFEST: &str = ".hotpress-manifest";
/// Version 2 added each file's SHA-256 (version 1 entries are unpacked anew).
const FORMAT: &str = "hotpress-fmu-cache 2";
/// Staging folders older than this are leftovers of a crashed run.
const STALE_STAGING: Duration = Duration::from_secs(24 * 3600);
/// Entries kept when a new one is unpacked: the most recently used ones...
const KEEP_ENTRIES: usize = 8;
/// ...and any used within this time (a running process may still use it).
const KEEP_RECENT: Duration = Duration::from_secs(3600);

/// How a cached unpack was satisfied.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CacheOutcome {
    /// The entry was there and checked.
    Hit,
    /// Unpacked now (first use of this archive).
    Unpacked,
    /// An entry was there but failed its check (the reason); unpacked anew.
    Replaced(String),
    /// Another run installed the entry while this one was unpacking; its entry is used.
    Raced,
}

/// An unpacked FMU in the cache, and what finding it cost.
#[derive(Debug, Clone)]
pub struct CachedUnpack {
    pub dir: PathBuf,
    /// SHA-256 of the archive, lower-case hex.
    pub content_hash: String,
    pub outcome: CacheOutcome,
    /// The archive was hashed now (false: the memo for this file was used).
    pub hashed: bool,
    /// Wall time of the hash (or memo look-up) and of the entry check plus any unpacking (s).
    pub hash_s: f64,
    pub entry_s: f64,
    /// SHA-256 of each unpacked file (lower-case hex), by its path inside the entry.
    pub file_hashes: HashMap<PathBuf, String>,
}

/// `HOTPRESS_FMU_CACHE`, else `$XDG_CACHE_HOME/hotpress/fmu`, else
/// `~/.cache/hotpress/fmu`, else `<temp>/hotpress-fmu-cache-<uid>`.
pub fn default_root() -> PathBuf {
    let env = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(p) = env("HOTPRESS_FMU_CACHE") {
        return p;
    }
    if let Some(p) = env("XDG_CACHE_HOME") {
        return p.join("hotpress").join("fmu");
    }
    if let Some(p) = env("HOME") {
        return p.join(".cache").join("hotpress").join("fmu");
    }
    // SAFETY: geteuid has no preconditions.
    std::env::temp_dir().join(format!("hotpress-fmu-cache-{}", unsafe { libc::geteuid() }))
}

fn cache_err(path: &Path, why: impl Into<String>) -> UnpackError {
    UnpackError::Cache {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

fn io_cache(path: &Path) -> impl Fn(io::Error) -> UnpackError + '_ {
    move |e| cache_err(path, e.to_string())
}

/// Creates the root (mode 0700) if needed and checks that it is ours and private.
fn prepare_root(root: &Path) -> Result<(), UnpackError> {
    if !root.exists() {
        fs::DirBuilder::new()
            .recursive(true)
            .mode(0o700)
            .create(root)
            .map_err(io_cache(root))?;
    }
    let m = fs::metadata(root).map_err(io_cache(root))?;
    if !m.is_dir() {
        return Err(cache_err(root, "is not a folder"));
    }
    // SAFETY: geteuid has no preconditions.
    if m.uid() != unsafe { libc::geteuid() } {
        return Err(cache_err(root, "belongs to another user"));
    }
    if m.permissions().mode() & 0o022 != 0 {
        return Err(cache_err(root, "is writable by group or others"));
    }
    {
        let p = root.join("by-file");
        if !p.is_dir() {
            fs::DirBuilder::new().mode(0o700).create(&p).or_else(
                |e| {
                    if p.is_dir() {
                        Ok(())
                    } else {
                        Err(cache_err(&p, e.to_string()))
                    }
                },
            )?;
        }
    }
    Ok(())
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of a file's bytes.
pub fn sha256_file(path: &Path) -> io::Result<String> {
    let mut f = File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(hex(&h.finalize()))
}

/// What identifies one version of a file on disk without reading it.
fn fingerprint(path: &Path) -> io::Result<String> {
    let canonical = fs::canonicalize(path)?;
    let m = fs::metadata(&canonical)?;
    Ok(format!(
        "{}\n{} {} {} {}.{:09} {}.{:09}",
        canonical.display(),
        m.dev(),
        m.ino(),
        m.size(),
        m.mtime(),
        m.mtime_nsec(),
        m.ctime(),
        m.ctime_nsec()
    ))
}

fn is_hash(s: &str) -> bool {
    s.len() == 64 && s.bytes().all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase())
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut t = tempfile::Builder::new().prefix(".tmp-").tempfile_in(dir)?;
    t.write_all(bytes)?;
    t.as_file().sync_data()?;
    t.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// The archive's content hash, from the memo when the file is unchanged. Returns (hash, hashed now).
fn archive_hash(fmu: &Path, root: &Path) -> Result<(String, bool), UnpackError> {
    let open_err = |source| UnpackError::Open {
        path: fmu.to_path_buf(),
        source,
    };
    let fp = fingerprint(fmu).map_err(open_err)?;
    let memo = root.join("by-file").join(hex(&Sha256::digest(fp.as_bytes())));
    if let Ok(s) = fs::read_to_string(&memo) {
        let s = s.trim();
        if is_hash(s) {
            return Ok((s.to_string(), false));
        }
    }
    let h = sha256_file(fmu).map_err(open_err)?;
    // memoise only if the file did not change while it was read
    if fingerprint(fmu).map_err(open_err)? == fp {
        // a failed memo write costs a re-hash next time, nothing else
        let _ = write_atomic(&memo, h.as_bytes());
    }
    Ok((h, true))
}

fn mtime_ns(m: &fs::Metadata) -> i128 {
    m.mtime() as i128 * 1_000_000_000 + m.mtime_nsec() as i128
}

/// Checks an entry against its manifest; its files' hashes, or Err(reason) when it is not usable.
fn check_entry(dir: &Path, hash: &str) -> Result<HashMap<PathBuf, String>, String> {
    let text = fs::read_to_string(dir.join(MANIFEST)).map_err(|e| format!("no readable manifest ({e})"))?;
    let mut lines = text.lines();
    let header = format!("{FORMAT} {hash}");
    if lines.next() != Some(header.as_str()) {
        return Err("manifest header does not name this archive in this format".into());
    }
    let mut hashes = HashMap::new();
    for line in lines {
        if line == "end" {
            return if hashes.is_empty() {
                Err("manifest lists no files".into())
            } else {
                Ok(hashes)
            };
        }
        let malformed = || format!("malformed manifest line {line:?}");
        let mut parts = line.splitn(4, ' ');
        let (Some(size), Some(mtime), Some(sha), Some(rel)) = (parts.next(), parts.next(), parts.next(), parts.next()) else {
            return Err(malformed());
        };
        let (Ok(size), Ok(mtime)) = (size.parse::<u64>(), mtime.parse::<i128>()) else {
            return Err(malformed());
        };
        if !is_hash(sha) {
            return Err(malformed());
        }
        let rel = zip_unpack::safe_relative_path(rel).map_err(|e| e.to_string())?;
        let m = fs::symlink_metadata(dir.join(&rel)).map_err(|e| format!("{} is missing ({e})", rel.display()))?;
        if !m.is_file() || m.size() != size {
            return Err(format!("{} has {} bytes, the manifest says {size}", rel.display(), m.size()));
        }
        if mtime_ns(&m) != mtime {
            return Err(format!("{} was modified after it was unpacked", rel.display()));
        }
        hashes.insert(rel, sha.to_string());
    }
    Err("manifest is truncated (no end line)".into())
}

/// Unpacks into a staging folder under root and writes the manifest
/// (hashing every file once, here, so that a hit never reads them).
fn stage(fmu: &Path, limits: UnpackLimits, root: &Path, hash: &str) -> Result<(tempfile::TempDir, HashMap<PathBuf, String>), UnpackError> {
    let staging = tempfile::Builder::new()
        .prefix(".staging-")
        .tempdir_in(root)
        .map_err(UnpackError::TempDir)?;
    let files = zip_unpack::unpack_into(fmu, limits, staging.path())?;
    let mut manifest = format!("{FORMAT} {hash}\n");
    let mut hashes = HashMap::new();
    for f in &files {
        let name = f.rel.to_string_lossy();
        if name.contains('\n') || name.contains('\r') || f.rel.to_str().is_none() {
            return Err(cache_err(root, format!("entry name {name:?} cannot be recorded in the manifest")));
        }
        let path = staging.path().join(&f.rel);
        let m = fs::metadata(&path).map_err(io_cache(root))?;
        let sha = sha256_file(&path).map_err(io_cache(&path))?;
        manifest.push_str(&format!("{} {} {} {}\n", m.size(), mtime_ns(&m), sha, name));
        hashes.insert(f.rel.clone(), sha);
    }
    if files.is_empty() {
        return Err(cache_err(root, "the archive has no files"));
    }
    manifest.push_str("end\n");
    let mp = staging.path().join(MANIFEST);
    fs::write(&mp, manifest).map_err(io_cache(&mp))?;
    Ok((staging, hashes))
}

/// Moves an entry aside (atomically) and removes it.
fn evict(root: &Path, dir: &Path) -> Result<(), UnpackError> {
    let trash = tempfile::Builder::new()
        .prefix(".trash-")
        .tempdir_in(root)
        .map_err(UnpackError::TempDir)?;
    let target = trash.path().join("entry");
    match fs::rename(dir, &target) {
        Ok(()) => Ok(()),
        // someone else moved it first
        Err(_) if !dir.exists() => Ok(()),
        Err(e) => Err(cache_err(dir, format!("cannot move the stale entry aside: {e}"))),
    }
    // `trash` drops here and removes the entry with it
}

/// Marks an entry as used now (its manifest's mtime), for the eviction order.
fn touch(dir: &Path) {
    if let Ok(f) = File::options().append(true).open(dir.join(MANIFEST)) {
        let _ = f.set_modified(SystemTime::now());
    }
}

/// Removes staging and trash folders left by runs that crashed long ago,
/// and entries beyond the `KEEP_ENTRIES` most recently used that nobody
/// used within `KEEP_RECENT` (rebuilt FMUs would otherwise pile up).
fn sweep(root: &Path) {
    let Ok(entries) = fs::read_dir(root) else { return };
    let now = SystemTime::now();
    let mut cached: Vec<(SystemTime, PathBuf)> = Vec::new();
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if is_hash(&name) {
            let used = fs::metadata(e.path().join(MANIFEST))
                .and_then(|m| m.modified())
                .unwrap_or(SystemTime::UNIX_EPOCH);
            cached.push((used, e.path()));
            continue;
        }
        if !(name.starts_with(".staging-") || name.starts_with(".trash-")) {
            continue;
        }
        let old = e
            .metadata()
            .and_then(|m| m.modified())
            .ok()
            .and_then(|t| now.duration_since(t).ok())
            .is_some_and(|age| age > STALE_STAGING);
        if old {
            let _ = fs::remove_dir_all(e.path());
        }
    }
    cached.sort_by_key(|e| std::cmp::Reverse(e.0));
    for (used, dir) in cached.into_iter().skip(KEEP_ENTRIES) {
        if now.duration_since(used).is_ok_and(|age| age > KEEP_RECENT) {
            let _ = evict(root, &dir);
        }
    }
}

/// The unpacked folder of `fmu` in the cache at `root`, unpacking it there first if needed.
pub fn unpack_cached(fmu: &Path, limits: UnpackLimits, root: &Path) -> Result<CachedUnpack, UnpackError> {
    let t0 = Instant::now();
    prepare_root(root)?;
    let (hash, hashed) = archive_hash(fmu, root)?;
    let hash_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let dir = root.join(&hash);
    let done = |outcome, file_hashes| CachedUnpack {
        dir: dir.clone(),
        content_hash: hash.clone(),
        outcome,
        hashed,
        hash_s,
        entry_s: t1.elapsed().as_secs_f64(),
        file_hashes,
    };
    let mut replaced = None;
    if dir.exists() {
        match check_entry(&dir, &hash) {
            Ok(files) => {
                touch(&dir);
                return Ok(done(CacheOutcome::Hit, files));
            }
            Err(why) => {
                evict(root, &dir)?;
                replaced = Some(why);
            }
        }
    }
    sweep(root);
    let (staging, files) = stage(fmu, limits, root, &hash)?;
    for _ in 0..3 {
        match fs::rename(staging.path(), &dir) {
            Ok(()) => {
                // the staging TempDir now names nothing; dropping it is a no-op
                let outcome = match replaced {
                    Some(why) => CacheOutcome::Replaced(why),
                    None => CacheOutcome::Unpacked,
                };
                return Ok(done(outcome, files));
            }
            Err(_) if dir.exists() => {
                // another run installed it first: use theirs if it checks out
                if let Ok(theirs) = check_entry(&dir, &hash) {
                    return Ok(done(CacheOutcome::Raced, theirs));
                }
                evict(root, &dir)?;
            }
            Err(e) => return Err(cache_err(&dir, format!("cannot install the unpacked entry: {e}"))),
        }
    }
    Err(cache_err(&dir, "the entry kept being replaced by other runs"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;
    use tempfile::TempDir;
    use zip::write::SimpleFileOptions;

    fn archive(path: &Path, body: &[u8]) {
        let mut w = zip::ZipWriter::new(Cursor::new(Vec::new()));
        let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        w.start_file("modelDescription.xml", opts).unwrap();
        w.write_all(b"<x/>").unwrap();
        w.start_file("binaries/linux64/m.so", opts).unwrap();
        w.write_all(body).unwrap();
        fs::write(path, w.finish().unwrap().into_inner()).unwrap();
    }

    fn setup() -> (TempDir, PathBuf, PathBuf) {
        let t = TempDir::new().unwrap();
        let root = t.path().join("cache");
        let fmu = t.path().join("a.fmu");
        archive(&fmu, b"binary one");
        (t, root, fmu)
    }

    #[test]
    fn second_use_is_a_hit_from_the_memo() {
        let (_t, root, fmu) = setup();
        let a = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        assert_eq!(a.outcome, CacheOutcome::Unpacked);
        assert!(a.hashed);
        assert_eq!(a.content_hash, sha256_file(&fmu).unwrap());
        assert_eq!(fs::read(a.dir.join("binaries/linux64/m.so")).unwrap(), b"binary one");
        let b = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        assert_eq!(b.outcome, CacheOutcome::Hit);
        assert!(!b.hashed, "an unchanged archive is not hashed again");
        assert_eq!(a.dir, b.dir);
        assert_eq!(fs::metadata(&root).unwrap().permissions().mode() & 0o777, 0o700);
    }

    #[test]
    fn a_rebuilt_archive_gets_its_own_entry() {
        let (_t, root, fmu) = setup();
        let a = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        // rewrite in place with other content of the same length
        archive(&fmu, b"binary two");
        let b = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        assert!(b.hashed, "the memo must not survive a rewrite (ctime changes)");
        assert_ne!(a.content_hash, b.content_hash);
        assert_eq!(fs::read(b.dir.join("binaries/linux64/m.so")).unwrap(), b"binary two");
    }

    #[test]
    fn every_file_is_known_by_its_hash_and_old_manifests_are_replaced() {
        let (_t, root, fmu) = setup();
        let a = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        let so = PathBuf::from("binaries/linux64/m.so");
        let expect = hex(&Sha256::digest(b"binary one"));
        assert_eq!(a.file_hashes.get(&so), Some(&expect));
        assert_eq!(a.file_hashes.len(), 2, "{:?}", a.file_hashes);
        // a hit reads the hashes from the manifest, not from the files
        let b = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        assert_eq!(b.outcome, CacheOutcome::Hit);
        assert_eq!(b.file_hashes, a.file_hashes);
        // an entry written by format 1 (no hashes) is unpacked anew
        let m = a.dir.join(MANIFEST);
        let text = fs::read_to_string(&m).unwrap();
        let v1: String = text
            .lines()
            .enumerate()
            .map(|(i, l)| {
                let mut p: Vec<&str> = l.split(' ').collect();
                if i == 0 {
                    p[1] = "1";
                } else if p.len() == 4 {
                    p.remove(2);
                }
                p.join(" ") + "\n"
            })
            .collect();
        fs::write(&m, v1).unwrap();
        let c = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        assert!(
            matches!(&c.outcome, CacheOutcome::Replaced(w) if w.contains("format")),
            "{:?}",
            c.outcome
        );
        assert_eq!(c.file_hashes, a.file_hashes);
    }

    #[test]
    fn tampered_partial_and_foreign_entries_are_replaced() {
        let (_t, root, fmu) = setup();
        let a = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        let so = a.dir.join("binaries/linux64/m.so");
        // truncated file
        fs::write(&so, b"bin").unwrap();
        let b = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        assert!(
            matches!(&b.outcome, CacheOutcome::Replaced(w) if w.contains("bytes")),
            "{:?}",
            b.outcome
        );
        assert_eq!(fs::read(&so).unwrap(), b"binary one");
        // same size, rewritten later (the coarse file clock needs a tick to move)
        std::thread::sleep(Duration::from_millis(20));
        fs::write(&so, b"BINARY ONE").unwrap();
        let c = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        assert!(
            matches!(&c.outcome, CacheOutcome::Replaced(w) if w.contains("modified")),
            "{:?}",
            c.outcome
        );
        assert_eq!(fs::read(&so).unwrap(), b"binary one");
        // an interrupted unpack that somehow got the final name: no manifest
        fs::remove_file(a.dir.join(MANIFEST)).unwrap();
        let d = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        assert!(
            matches!(&d.outcome, CacheOutcome::Replaced(w) if w.contains("manifest")),
            "{:?}",
            d.outcome
        );
        // a deleted file
        fs::remove_file(&so).unwrap();
        let e = unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap();
        assert!(
            matches!(&e.outcome, CacheOutcome::Replaced(w) if w.contains("missing")),
            "{:?}",
            e.outcome
        );
        assert_eq!(
            unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap().outcome,
            CacheOutcome::Hit
        );
        // nothing left behind but the entry and the memo
        let names: Vec<String> = fs::read_dir(&root)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[test]
    fn old_unused_entries_are_evicted_recent_ones_kept() {
        let (t, root, _fmu) = setup();
        let mut dirs = Vec::new();
        for i in 0..KEEP_ENTRIES + 4 {
            let p = t.path().join(format!("v{i}.fmu"));
            archive(&p, format!("binary {i}").as_bytes());
            dirs.push(unpack_cached(&p, UnpackLimits::default(), &root).unwrap().dir);
        }
        // every entry was used just now: none is evicted
        assert!(dirs.iter().all(|d| d.exists()));
        // age the first four (last used two hours ago), then unpack one more
        let old = SystemTime::now() - Duration::from_secs(7200);
        for d in &dirs[..4] {
            File::options()
                .append(true)
                .open(d.join(MANIFEST))
                .unwrap()
                .set_modified(old)
                .unwrap();
        }
        let p = t.path().join("new.fmu");
        archive(&p, b"binary new");
        unpack_cached(&p, UnpackLimits::default(), &root).unwrap();
        // 12 entries before the new one: the 8 most recent stay, the 4 old ones beyond them go
        assert!(dirs[..4].iter().all(|d| !d.exists()));
        assert!(dirs[4..].iter().all(|d| d.exists()));
    }

    #[test]
    fn concurrent_runs_agree_on_one_entry() {
        let (_t, root, fmu) = setup();
        let outs: Vec<CachedUnpack> = std::thread::scope(|s| {
            let hs: Vec<_> = (0..6)
                .map(|_| s.spawn(|| unpack_cached(&fmu, UnpackLimits::default(), &root).unwrap()))
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert!(outs.iter().all(|o| o.dir == outs[0].dir));
        assert!(outs.iter().all(|o| !matches!(o.outcome, CacheOutcome::Replaced(_))));
        assert!(outs.iter().any(|o| o.outcome == CacheOutcome::Unpacked));
        assert_eq!(fs::read(outs[0].dir.join("binaries/linux64/m.so")).unwrap(), b"binary one");
        assert!(check_entry(&outs[0].dir, &outs[0].content_hash).is_ok());
    }

    #[test]
    fn a_shared_root_is_refused() {
        let (t, _root, fmu) = setup();
        let open = t.path().join("open");
        fs::create_dir(&open).unwrap();
        fs::set_permissions(&open, fs::Permissions::from_mode(0o777)).unwrap();
        let err = unpack_cached(&fmu, UnpackLimits::default(), &open).unwrap_err();
        assert!(err.to_string().contains("writable by group or others"), "{err}");
    }

    #[test]
    fn hostile_archives_are_still_refused() {
        let (t, root, _fmu) = setup();
        let p = t.path().join("slip.fmu");
        let mut w = zip::ZipWriter::new(Cursor::new(Vec::new()));
        w.start_file("../escape.txt", SimpleFileOptions::default()).unwrap();
        w.write_all(b"x").unwrap();
        fs::write(&p, w.finish().unwrap().into_inner()).unwrap();
        assert!(matches!(
            unpack_cached(&p, UnpackLimits::default(), &root),
            Err(UnpackError::UnsafePath { .. })
        ));
        assert!(!t.path().join("escape.txt").exists());
        // the failed staging folder is gone too
        assert!(fs::read_dir(&root).unwrap().all(|e| e.unwrap().file_name() == "by-file"));
    }
}
