//! `hotpress fmu`: packs the FMUs. The FMI glue lives in the `hotpress-fmu`
//! cdylib (which depends on this library, so this binary cannot link it);
//! instead the packer loads the built `libhotpress_fmu.so` and asks it for
//! each model's modelDescription.xml (`hotpress_fmu_model_description`), so
//! the description packed is always the one of the binary packed beside it.

use anyhow::{bail, Context, Result};
use std::ffi::{CStr, CString};
use std::io::Write;
use std::os::raw::{c_char, c_int};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct FmuArgs {
    #[command(subcommand)]
    command: Option<FmuCommand>,
    /// Output folder: writes <OUT>/fmi2/<model>.fmu and <OUT>/fmi3/<model>.fmu.
    #[arg(long, default_value = "target/fmu")]
    out: PathBuf,
    /// The built cdylib (default: libhotpress_fmu.so next to this executable,
    /// or $HOTPRESS_FMU_LIB).
    #[arg(long)]
    lib: Option<PathBuf>,
}

#[derive(clap::Subcommand)]
enum FmuCommand {
    /// An FMU for one scene, exposing that scene's walls (not implemented yet).
    Build {
        scene: PathBuf,
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 2)]
        fmi: u32,
    },
}

/// The FMI platform folder of this machine for each version.
fn platform(fmi: u32) -> Result<&'static str> {
    match (fmi, std::env::consts::OS, std::env::consts::ARCH) {
        (2, "linux", "x86_64") => Ok("linux64"),
        (3, "linux", "x86_64") => Ok("x86_64-linux"),
        (2, "linux", "x86") => Ok("linux32"),
        (3, "linux", "aarch64") => Ok("aarch64-linux"),
        (v, os, arch) => bail!("no FMI {v} platform name for {os}/{arch}"),
    }
}

fn find_library(explicit: Option<PathBuf>) -> Result<PathBuf> {
    if let Some(p) = explicit.or_else(|| std::env::var_os("HOTPRESS_FMU_LIB").map(PathBuf::from)) {
        return Ok(p);
    }
    let exe = std::env::current_exe().context("locating the hotpress executable")?;
    let dir = exe.parent().context("executable has no folder")?;
    for cand in [dir.join("libhotpress_fmu.so"), dir.join("../libhotpress_fmu.so")] {
        if cand.is_file() {
            return Ok(cand);
        }
    }
    bail!(
        "libhotpress_fmu.so not found next to {} (build it with `cargo build --release --workspace`, or pass --lib)",
        exe.display()
    )
}

/// What the packer needs from the library.
struct FmuLibrary {
    _lib: libloading::Library,
    models: Vec<String>,
    describe: unsafe extern "C" fn(*const c_char, c_int, *mut u8, usize) -> isize,
}

impl FmuLibrary {
    fn open(path: &Path) -> Result<Self> {
        // SAFETY: the library is our own cdylib; its initialisers have no side effects.
        let lib = unsafe { libloading::Library::new(path) }.with_context(|| format!("loading {}", path.display()))?;
        let (models, describe) = unsafe {
            let names: libloading::Symbol<unsafe extern "C" fn() -> *const c_char> = lib
                .get(b"hotpress_fmu_models")
                .context("library lacks hotpress_fmu_models (not a hotpress FMU binary?)")?;
            let d: libloading::Symbol<unsafe extern "C" fn(*const c_char, c_int, *mut u8, usize) -> isize> = lib
                .get(b"hotpress_fmu_model_description")
                .context("library lacks hotpress_fmu_model_description")?;
            let m = CStr::from_ptr(names()).to_str()?.split_whitespace().map(String::from).collect();
            (m, *d)
        };
        Ok(FmuLibrary {
            _lib: lib,
            models,
            describe,
        })
    }

    fn model_description(&self, model: &str, fmi: u32) -> Result<String> {
        let name = CString::new(model)?;
        let n = unsafe { (self.describe)(name.as_ptr(), fmi as c_int, std::ptr::null_mut(), 0) };
        if n < 0 {
            bail!("the library has no FMI {fmi} description of {model}");
        }
        let mut buf = vec![0u8; n as usize];
        let m = unsafe { (self.describe)(name.as_ptr(), fmi as c_int, buf.as_mut_ptr(), buf.len()) };
        if m != n {
            bail!("model description of {model} changed length while reading");
        }
        Ok(String::from_utf8(buf)?)
    }
}

/// Writes one .fmu: modelDescription.xml and the binary under binaries/<platform>/<model>.so.
fn write_fmu(path: &Path, xml: &str, binary: &[u8], model: &str, fmi: u32) -> Result<()> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    let tmp = path.with_extension("fmu.tmp");
    let file = std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    zip.start_file("modelDescription.xml", opts)?;
    zip.write_all(xml.as_bytes())?;
    zip.add_directory("binaries/", opts)?;
    zip.add_directory(format!("binaries/{}/", platform(fmi)?), opts)?;
    zip.start_file(format!("binaries/{}/{model}.so", platform(fmi)?), opts.unix_permissions(0o755))?;
    zip.write_all(binary)?;
    zip.add_directory("documentation/", opts)?;
    zip.start_file("documentation/index.html", opts)?;
    zip.write_all(
        format!("<html><body><h1>{model}</h1><p>hotpress FMI {fmi}.0 co-simulation FMU. See docs/fmu.md in the hotpress repository.</p></body></html>\n").as_bytes(),
    )?;
    zip.finish()?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

pub fn run(args: FmuArgs) -> Result<()> {
    if let Some(FmuCommand::Build { scene, out, fmi }) = args.command {
        let _ = (out, fmi);
        bail!(
            "scene FMUs are not implemented yet ({}): `hotpress fmu` builds the chain and rod FMUs; see docs/fmu.md, Limits",
            scene.display()
        );
    }
    let lib_path = find_library(args.lib)?;
    let lib = FmuLibrary::open(&lib_path)?;
    let binary = std::fs::read(&lib_path).with_context(|| format!("reading {}", lib_path.display()))?;
    for model in &lib.models {
        for fmi in [2u32, 3] {
            let xml = lib.model_description(model, fmi)?;
            let path = args.out.join(format!("fmi{fmi}")).join(format!("{model}.fmu"));
            write_fmu(&path, &xml, &binary, model, fmi)?;
            println!("{}", path.display());
        }
    }
    Ok(())
}
