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
    /// An FMU for one scene (model `hotpress_bed`): inputs and outputs per
    /// wall of the scene's box, the scene carried in resources/.
    Build {
        /// Scene file (TOML, see `hotpress bed`).
        scene: PathBuf,
        /// The .fmu to write.
        #[arg(long)]
        out: PathBuf,
        /// FMI version: 2 or 3.
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(2..=3))]
        fmi: u32,
        /// The built cdylib (default: libhotpress_fmu.so next to this executable, or $HOTPRESS_FMU_LIB).
        #[arg(long)]
        lib: Option<PathBuf>,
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
    describe_scene: Option<SceneDescribe>,
}

type SceneDescribe = unsafe extern "C" fn(*const c_char, c_int, *mut u8, usize, *mut u8, usize, *mut usize) -> isize;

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
        // SAFETY: as above; an older library simply lacks the symbol.
        let describe_scene = unsafe { lib.get::<SceneDescribe>(b"hotpress_fmu_scene_description").ok().map(|s| *s) };
        Ok(FmuLibrary {
            _lib: lib,
            models,
            describe,
            describe_scene,
        })
    }

    /// modelDescription.xml of the scene FMU of `scene`, as the library makes it.
    fn scene_description(&self, scene: &Path, fmi: u32) -> Result<String> {
        let f = self
            .describe_scene
            .context("the library lacks hotpress_fmu_scene_description (rebuild it: `cargo build --release --workspace`)")?;
        let path = CString::new(scene.to_str().context("scene path is not UTF-8")?)?;
        let mut err = vec![0u8; 4096];
        let mut err_len = 0usize;
        let call = |buf: *mut u8, cap: usize, err: &mut [u8], err_len: &mut usize| unsafe {
            f(path.as_ptr(), fmi as c_int, buf, cap, err.as_mut_ptr(), err.len(), err_len)
        };
        let n = call(std::ptr::null_mut(), 0, &mut err, &mut err_len);
        if n < 0 {
            bail!("{}: {}", scene.display(), String::from_utf8_lossy(&err[..err_len]));
        }
        let mut buf = vec![0u8; n as usize];
        let m = call(buf.as_mut_ptr(), buf.len(), &mut err, &mut err_len);
        if m != n {
            bail!("model description of {} changed length while reading", scene.display());
        }
        Ok(String::from_utf8(buf)?)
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

/// Writes one .fmu: modelDescription.xml, the binary under
/// binaries/<platform>/<model>.so, and `resources` (name in resources/, bytes).
fn write_fmu(path: &Path, xml: &str, binary: &[u8], model: &str, fmi: u32, resources: &[(String, Vec<u8>)]) -> Result<()> {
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
    if !resources.is_empty() {
        zip.add_directory("resources/", opts)?;
        for (name, bytes) in resources {
            zip.start_file(format!("resources/{name}"), opts)?;
            zip.write_all(bytes)?;
        }
    }
    zip.finish()?;
    std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// The files a scene FMU carries in resources/: the scene as written, and
/// the CSV packing it names (under the same relative path).
fn scene_resources(scene: &Path) -> Result<Vec<(String, Vec<u8>)>> {
    let parsed = hotpress::scene::Scene::from_file(scene)?;
    let mut files = vec![(
        hotpress_scene_file().to_string(),
        std::fs::read(scene).with_context(|| format!("reading {}", scene.display()))?,
    )];
    if let hotpress::scene::ParticlesEntry::Csv { path, .. } = &parsed.particles {
        let inside = path.is_relative() && path.components().all(|c| matches!(c, std::path::Component::Normal(_)));
        if !inside {
            bail!(
                "particles.path = {}: a scene FMU carries its packing in resources/, so the path must be relative and inside the scene's folder",
                path.display()
            );
        }
        let file = parsed.base_dir.join(path);
        let bytes = std::fs::read(&file).with_context(|| format!("reading {}", file.display()))?;
        files.push((path.to_str().context("packing path is not UTF-8")?.replace('\\', "/"), bytes));
    }
    Ok(files)
}

/// The scene's name inside resources/ (the library's `bed::SCENE_FILE`).
fn hotpress_scene_file() -> &'static str {
    "scene.toml"
}

pub fn run(args: FmuArgs) -> Result<()> {
    if let Some(FmuCommand::Build { scene, out, fmi, lib }) = args.command {
        let files = scene_resources(&scene)?;
        let lib_path = find_library(lib.or(args.lib))?;
        let library = FmuLibrary::open(&lib_path)?;
        let xml = library.scene_description(&scene, fmi)?;
        let binary = std::fs::read(&lib_path).with_context(|| format!("reading {}", lib_path.display()))?;
        write_fmu(&out, &xml, &binary, "hotpress_bed", fmi, &files)?;
        println!("{}", out.display());
        return Ok(());
    }
    let lib_path = find_library(args.lib)?;
    let lib = FmuLibrary::open(&lib_path)?;
    let binary = std::fs::read(&lib_path).with_context(|| format!("reading {}", lib_path.display()))?;
    for model in &lib.models {
        for fmi in [2u32, 3] {
            let xml = lib.model_description(model, fmi)?;
            let path = args.out.join(format!("fmi{fmi}")).join(format!("{model}.fmu"));
            write_fmu(&path, &xml, &binary, model, fmi, &[])?;
            println!("{}", path.display());
        }
    }
    Ok(())
}
