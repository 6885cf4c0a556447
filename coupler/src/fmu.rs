//! A loaded FMU: its unpacked folder, model description and binary.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::{Arc, LazyLock, Mutex, Weak};
use std::time::Instant;

use libloading::Library;
use tempfile::TempDir;

use crate::error::Error;
use crate::ffi2::Fmi2Api;
use crate::ffi3::Fmi3Api;
use crate::model_description::{self, FmiVersion, ModelDescription, Variable};
use crate::unpack_cache::{self, CacheOutcome};
use crate::zip_unpack::{self, UnpackLimits};

/// How an FMU is imported.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    pub limits: UnpackLimits,
    /// Shared libraries to load with `RTLD_NOW | RTLD_GLOBAL` before the FMU
    /// binary, so that its undefined symbols resolve against them.
    ///
    /// pythonfmu's binary calls into libpython without linking it (it
    /// expects to be loaded by a Python process, as in fmpy); a Rust host
    /// must therefore preload libpython (`sysconfig`'s LIBDIR/LDLIBRARY).
    /// Preloaded libraries stay loaded for the life of the process: the
    /// FMU's code may have registered callbacks into them (Python's atexit,
    /// threads), and unloading them under it would crash.
    pub preload: Vec<PathBuf>,
    /// Unpack into the content-addressed cache at this root (see
    /// `unpack_cache`) instead of a private temporary folder: an archive
    /// is then inflated once, and loading it again in this process returns
    /// the already loaded `Fmu` (one library for every instance).
    pub cache: Option<PathBuf>,
    /// With the cache: an archive whose binary has the same bytes (SHA-256)
    /// as one already loaded in this process shares that library instead
    /// of a dlopen of its own (`LoadReport::shared_binary`).
    ///
    /// Off by default: the two FMUs then share the library's globals and
    /// the path it reports for itself (dladdr), which breaks a binary that
    /// keeps per-model state in globals or finds its files next to itself
    /// (a generic runtime shipped in several FMUs). hotpress's own FMUs are
    /// safe (per-instance state only, the model chosen by the instantiation
    /// token, resources from fmuResourceLocation) and `hotpress couple`
    /// turns it on for them.
    pub share_binaries: bool,
}

impl ImportOptions {
    /// The default options with the cache at `unpack_cache::default_root()`.
    pub fn cached() -> Self {
        ImportOptions {
            cache: Some(unpack_cache::default_root()),
            ..Default::default()
        }
    }
}

/// What one `load` did and what each part cost (wall time, s).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadReport {
    /// None: unpacked into a private temporary folder.
    pub cache: Option<CacheOutcome>,
    /// The archive was hashed (false: memo, or no cache).
    pub hashed: bool,
    /// The `Fmu` was already loaded in this process and is shared.
    pub reused: bool,
    /// Another FMU loaded in this process carries the same binary (by the
    /// SHA-256 the unpack cache recorded): its library was shared, no dlopen.
    pub shared_binary: bool,
    pub hash_s: f64,
    /// Unpacking, or the cache entry's check (plus unpacking on a miss).
    pub unpack_s: f64,
    /// Reading and parsing modelDescription.xml.
    pub parse_s: f64,
    /// dlopen of the binary and resolving its FMI functions.
    pub dlopen_s: f64,
    pub total_s: f64,
}

/// An FMU loaded from the cache in this process, by content hash.
type LoadedEntry = (String, Weak<Fmu>);
static LOADED: LazyLock<Mutex<Vec<LoadedEntry>>> = LazyLock::new(|| Mutex::new(Vec::new()));

/// A binary loaded from the cache in this process, by the SHA-256 of its
/// bytes (`ImportOptions::share_binaries`).
///
/// hotpress's chain and rod FMUs ship one library that serves both models
/// (chosen by the instantiation token); sharing it saves the second dlopen,
/// 0.3-0.7 ms of page faults on this VM, a quarter of the README's coupled run.
type LoadedLibrary = (String, Weak<Library>);
static LIBRARIES: LazyLock<Mutex<Vec<LoadedLibrary>>> = LazyLock::new(|| Mutex::new(Vec::new()));

/// Opens `binary`, or shares the library already loaded with the same content hash.
fn open_library(binary: &Path, sha: Option<&str>, report: &mut LoadReport) -> Result<Arc<Library>, Error> {
    let open = || {
        // SAFETY: loading runs the FMU's initialisers: trusting the FMU's
        // code is inherent to importing it.
        unsafe { Library::new(binary) }.map(Arc::new).map_err(|source| Error::Load {
            path: binary.to_path_buf(),
            source,
        })
    };
    let Some(sha) = sha else { return open() };
    let mut loaded = LIBRARIES.lock().unwrap_or_else(|e| e.into_inner());
    loaded.retain(|(_, w)| w.strong_count() > 0);
    if let Some(lib) = loaded.iter().find(|(h, _)| h == sha).and_then(|(_, w)| w.upgrade()) {
        report.shared_binary = true;
        return Ok(lib);
    }
    let lib = open()?;
    loaded.push((sha.to_string(), Arc::downgrade(&lib)));
    Ok(lib)
}

/// Where the unpacked files live.
enum Unpacked {
    /// Removed when the `Fmu` drops.
    Private(TempDir),
    /// A cache entry (kept).
    Cached(PathBuf),
}

impl Unpacked {
    fn path(&self) -> &Path {
        match self {
            Unpacked::Private(t) => t.path(),
            Unpacked::Cached(p) => p,
        }
    }
}

pub(crate) enum Api {
    V2(Fmi2Api),
    V3(Fmi3Api),
}

pub struct Fmu {
    pub md: ModelDescription,
    pub(crate) api: Api,
    by_name: HashMap<String, usize>,
    /// The binary (perhaps shared: `open_library`); its function pointers
    /// in `api` are valid while it lives. Declared before `dir` so it is
    /// unloaded before the folder goes.
    _lib: Arc<Library>,
    dir: Unpacked,
    source: PathBuf,
}

/// The binaries/ subfolder name for this platform.
pub fn platform_folder(version: FmiVersion) -> &'static str {
    match (version, std::env::consts::ARCH) {
        (FmiVersion::V2, "x86_64") => "linux64",
        (FmiVersion::V2, "x86") => "linux32",
        (FmiVersion::V2, _) => "linux64",
        (FmiVersion::V3, "aarch64") => "aarch64-linux",
        (FmiVersion::V3, _) => "x86_64-linux",
    }
}

fn preload(path: &Path) -> Result<(), Error> {
    use libloading::os::unix::{Library as UnixLibrary, RTLD_GLOBAL, RTLD_NOW};
    // SAFETY: loading a library runs its initialisers; the caller chose it.
    let lib = unsafe { UnixLibrary::open(Some(path), RTLD_NOW | RTLD_GLOBAL) }.map_err(|source| Error::Preload {
        path: path.to_path_buf(),
        source,
    })?;
    // Kept loaded for the process lifetime (see ImportOptions::preload).
    std::mem::forget(lib);
    Ok(())
}

impl Fmu {
    /// Unpacks, parses and loads `path`.
    pub fn load(path: &Path, options: &ImportOptions) -> Result<Arc<Fmu>, Error> {
        Ok(Fmu::load_reported(path, options)?.0)
    }

    /// `load`, with what it did and cost.
    pub fn load_reported(path: &Path, options: &ImportOptions) -> Result<(Arc<Fmu>, LoadReport), Error> {
        let start = Instant::now();
        let mut report = LoadReport::default();
        let (dir, hash, file_hashes) = match &options.cache {
            None => {
                let dir = zip_unpack::unpack(path, options.limits)?;
                report.unpack_s = start.elapsed().as_secs_f64();
                (Unpacked::Private(dir), None, HashMap::new())
            }
            Some(root) => {
                let c = unpack_cache::unpack_cached(path, options.limits, root)?;
                report.cache = Some(c.outcome);
                report.hashed = c.hashed;
                report.hash_s = c.hash_s;
                report.unpack_s = c.entry_s;
                let mut loaded = LOADED.lock().unwrap_or_else(|e| e.into_inner());
                loaded.retain(|(_, w)| w.strong_count() > 0);
                if let Some(f) = loaded.iter().find(|(h, _)| *h == c.content_hash).and_then(|(_, w)| w.upgrade()) {
                    report.reused = true;
                    report.total_s = start.elapsed().as_secs_f64();
                    return Ok((f, report));
                }
                (Unpacked::Cached(c.dir), Some(c.content_hash), c.file_hashes)
            }
        };
        let fmu = Fmu::open_unpacked(path, dir, &file_hashes, options, &mut report)?;
        if let Some(h) = hash {
            LOADED.lock().unwrap_or_else(|e| e.into_inner()).push((h, Arc::downgrade(&fmu)));
        }
        report.total_s = start.elapsed().as_secs_f64();
        Ok((fmu, report))
    }

    /// `file_hashes`: the cache's SHA-256 of each unpacked file (empty for a private unpack).
    fn open_unpacked(
        path: &Path,
        dir: Unpacked,
        file_hashes: &HashMap<PathBuf, String>,
        options: &ImportOptions,
        report: &mut LoadReport,
    ) -> Result<Arc<Fmu>, Error> {
        let t_parse = Instant::now();
        let md_path = dir.path().join("modelDescription.xml");
        if !md_path.is_file() {
            return Err(Error::NoModelDescription);
        }
        let size = fs::metadata(&md_path)
            .map_err(|source| Error::Io {
                path: md_path.clone(),
                source,
            })?
            .len();
        if size > model_description::MAX_XML_BYTES as u64 {
            return Err(model_description::ParseError::TooLarge {
                size: size as usize,
                limit: model_description::MAX_XML_BYTES,
            }
            .into());
        }
        let text = fs::read(&md_path).map_err(|source| Error::Io {
            path: md_path.clone(),
            source,
        })?;
        let text = String::from_utf8(text).map_err(|e| model_description::ParseError::Xml {
            line: 1,
            message: format!("not UTF-8: {e}"),
        })?;
        let md = model_description::parse(&text)?;
        let cs = md.co_simulation.as_ref().ok_or_else(|| Error::NotCoSimulation {
            model: md.model_name.clone(),
        })?;
        let folder = platform_folder(md.fmi_version);
        let binary_rel = Path::new("binaries").join(folder).join(format!("{}.so", cs.model_identifier));
        let binary = dir.path().join(&binary_rel);
        if !binary.is_file() {
            let found = fs::read_dir(dir.path().join("binaries"))
                .map(|entries| {
                    let mut names: Vec<String> = entries
                        .filter_map(|e| e.ok())
                        .map(|e| e.file_name().to_string_lossy().into_owned())
                        .collect();
                    names.sort();
                    names.join(", ")
                })
                .unwrap_or_default();
            return Err(Error::MissingBinary {
                expected: binary_rel,
                found: if found.is_empty() { "none".into() } else { found },
            });
        }
        report.parse_s = t_parse.elapsed().as_secs_f64();
        let t_open = Instant::now();
        for p in &options.preload {
            preload(p)?;
        }
        let sha = file_hashes.get(&binary_rel).filter(|_| options.share_binaries);
        let lib = open_library(&binary, sha.map(String::as_str), report)?;
        let api = match md.fmi_version {
            FmiVersion::V2 => Api::V2(Fmi2Api::load(&lib)?),
            FmiVersion::V3 => Api::V3(Fmi3Api::load(&lib)?),
        };
        let by_name = md.variables.iter().enumerate().map(|(i, v)| (v.name.clone(), i)).collect();
        report.dlopen_s = t_open.elapsed().as_secs_f64();
        Ok(Arc::new(Fmu {
            md,
            api,
            by_name,
            _lib: lib,
            dir,
            source: path.to_path_buf(),
        }))
    }

    /// The unpacked folder (removed when the `Fmu` drops, unless it is a cache entry).
    pub fn dir(&self) -> &Path {
        self.dir.path()
    }

    /// The .fmu file this was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    pub fn variable(&self, name: &str) -> Result<&Variable, Error> {
        self.by_name
            .get(name)
            .map(|&i| &self.md.variables[i])
            .ok_or_else(|| Error::UnknownVariable(name.to_string()))
    }

    pub fn model_identifier(&self) -> &str {
        self.md
            .co_simulation
            .as_ref()
            .map(|c| c.model_identifier.as_str())
            .unwrap_or_default()
    }

    pub fn capabilities(&self) -> &model_description::CoSimulation {
        // load() refuses FMUs without a CoSimulation element.
        self.md.co_simulation.as_ref().expect("checked in load")
    }
}

/// `file://` URI of a folder, as FMI 2.0's fmuResourceLocation wants;
/// bytes outside the URI's unreserved set are percent-encoded.
pub fn file_uri(path: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    let mut s = String::from("file://");
    for &b in path.as_os_str().as_bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uri_is_encoded() {
        assert_eq!(file_uri(Path::new("/tmp/a b/résources")), "file:///tmp/a%20b/r%C3%A9sources");
    }
}
