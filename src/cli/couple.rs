//! `hotpress couple`: the chain with particle zones next to the walls and the
//! continuum rod between them, coupled through FMI (the chain FMU's
//! instances for the zones), optionally checked against the full chain.

use super::chain::ChainFlags;
use anyhow::{bail, Context, Result};
use hotpress::atomic_write;
use hotpress::multiscale::fmi;
use hotpress::multiscale::setup::{self, CaseSpec, ComponentBackend};
use hotpress_coupler::fmu::LoadReport;
use hotpress_coupler::multiscale::driver::{DriverOptions, Zones};
use hotpress_coupler::multiscale::Scheme;
use hotpress_coupler::unpack_cache::CacheOutcome;
use hotpress_coupler::ImportOptions;
use serde_json::json;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct CoupleArgs {
    #[command(flatten)]
    pub chain: ChainFlags,
    /// `auto` (grown until the indicator's error estimate is within --tolerance) or N_LEFT,N_RIGHT.
    #[arg(long, default_value = "auto")]
    pub zones: String,
    /// Run the full particle chain beside it and report the errors.
    #[arg(long)]
    pub check_full: bool,
    /// Accuracy the auto zones aim at (relative error in stress and heat flow).
    #[arg(long, default_value_t = 0.01)]
    pub tolerance: f64,
    /// Interface scheme: newton, iqn-ils or gauss-seidel-aitken.
    #[arg(long, default_value = "newton")]
    pub scheme: String,
    /// Where the particle zones run: fmi (the chain FMU), in-process, or auto
    /// (fmi when the chain FMU is found or can be packed, else in-process, said on stderr).
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// The chain FMU (default: target/fmu/fmi2/hotpress_chain.fmu, packed with `hotpress fmu` when missing).
    #[arg(long)]
    pub fmu: Option<PathBuf>,
    /// Where unpacked FMUs are cached: a folder, or `off` (unpack into a
    /// private temporary folder every run). Default: $HOTPRESS_FMU_CACHE,
    /// else ~/.cache/hotpress/fmu.
    #[arg(long)]
    pub fmu_cache: Option<String>,
    /// Particles per side the auto zones start from.
    #[arg(long, default_value_t = 16)]
    pub zone_start: usize,
    /// Cells of the rod at most (one per particle it stands for, up to this).
    /// (100: the stress and heat-flow errors against the full chain are
    /// those of 2000 cells to 4 digits, the displacement field's 2.8e-4 of
    /// the stroke instead of 2.3e-4; docs/multiscale.md)
    #[arg(long, default_value_t = 100)]
    pub rod_cells: usize,
    /// Newton's zone sensitivities: `derivatives` (the zones' own
    /// linearisation: the chain FMU's directional derivatives, or the
    /// library's in process; the faster, docs/multiscale.md; `fmi` is an
    /// alias) or `differences` (of zone solves).
    #[arg(long, default_value = "derivatives")]
    pub zone_derivatives: String,
    #[arg(long)]
    pub json: Option<PathBuf>,
}

pub fn parse_zones(s: &str, tolerance: f64, start: usize) -> Result<Zones> {
    if s == "auto" {
        if !(tolerance > 0.0 && tolerance < 1.0) {
            bail!("invalid tolerance: {tolerance} (allowed: between 0 and 1, exclusive)");
        }
        return Ok(Zones::Auto { tolerance, start });
    }
    let parts: Vec<&str> = s.split(',').collect();
    let p = |t: &str| t.trim().parse::<usize>().ok();
    match parts.as_slice() {
        [a, b] => match (p(a), p(b)) {
            (Some(a), Some(b)) => Ok(Zones::Fixed(a, b)),
            _ => bail!("invalid zones: {s} (allowed: auto, or N_LEFT,N_RIGHT with non-negative integers)"),
        },
        _ => bail!("invalid zones: {s} (allowed: auto, or N_LEFT,N_RIGHT with non-negative integers)"),
    }
}

/// The chain FMU: the given path, target/fmu, or packed now with `hotpress
/// fmu` (also when the FMU library built beside this executable is newer
/// than the packed FMU: a rebuilt workspace must not run a stale FMU).
pub fn chain_fmu(explicit: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = explicit {
        if !p.is_file() {
            bail!("invalid fmu: {} (allowed: an existing .fmu file)", p.display());
        }
        return Ok(p.to_path_buf());
    }
    let default = PathBuf::from("target/fmu/fmi2/hotpress_chain.fmu");
    let exe = std::env::current_exe().context("locating the hotpress executable")?;
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let library = exe.with_file_name("libhotpress_fmu.so");
    match (modified(&default), modified(&library)) {
        (Some(fmu), Some(lib)) if lib > fmu => {
            eprintln!("{} is older than {}: packing it again", default.display(), library.display())
        }
        (Some(_), _) => return Ok(default),
        (None, _) => {}
    }
    let status = std::process::Command::new(exe)
        .args(["fmu", "--out", "target/fmu"])
        .status()
        .context("running `hotpress fmu --out target/fmu`")?;
    if !status.success() || !default.is_file() {
        bail!("no chain FMU at {} and `hotpress fmu --out target/fmu` could not pack one (build the workspace first: cargo build --release --workspace), or pass --backend in-process", default.display());
    }
    Ok(default)
}

pub fn run(args: CoupleArgs) -> Result<()> {
    let spec = args.chain.spec()?;
    let path = args.chain.path_options()?;
    let zones = parse_zones(&args.zones, args.tolerance, args.zone_start)?;
    let scheme = Scheme::parse(&args.scheme)?;
    // hotpress's chain and rod FMUs carry one library (ImportOptions::share_binaries)
    let mut import = ImportOptions {
        share_binaries: true,
        ..ImportOptions::cached()
    };
    match args.fmu_cache.as_deref() {
        None => {}
        Some("off") => import.cache = None,
        Some(dir) => import.cache = Some(PathBuf::from(dir)),
    }
    let clock = std::time::Instant::now();
    let cpu0 = setup::thread_cpu_s();
    let mut loads: Vec<(&str, LoadReport)> = Vec::new();
    // the FMUs carry the default contact laws only
    let default_laws =
        spec.conductance == hotpress::laws::ConductanceModel::default() && spec.expansion == hotpress::laws::ExpansionLaw::default();
    let mut load_fmi = || -> Result<ComponentBackend> {
        if !default_laws {
            bail!("the chain FMU has the default --conductance and --expansion only (use --backend in-process for others)");
        }
        let (chain, report) = fmi::load_reported(&chain_fmu(args.fmu.as_deref())?, &import)?;
        loads.push(("chain", report));
        // the rod FMU beside it (every scheme: its ends take either kind)
        let rod_path = chain.source().with_file_name("hotpress_rod.fmu");
        let rod = if rod_path.is_file() {
            let (rod, report) = fmi::load_reported(&rod_path, &import)?;
            loads.push(("rod", report));
            Some(rod)
        } else {
            None
        };
        Ok(ComponentBackend::Fmi { chain, rod })
    };
    let backend = match args.backend.as_str() {
        "in-process" => ComponentBackend::InProcess,
        "fmi" => load_fmi()?,
        "auto" => match load_fmi() {
            Ok(b) => b,
            Err(e) => {
                eprintln!("note: components run in-process ({e:#})");
                ComponentBackend::InProcess
            }
        },
        other => bail!("invalid backend: {other} (allowed: auto, fmi, in-process)"),
    };
    let backend_name = match &backend {
        ComponentBackend::InProcess => "in-process",
        ComponentBackend::Fmi { rod: Some(_), .. } => "fmi (chain zones and rod)",
        ComponentBackend::Fmi { rod: None, .. } => "fmi (chain zones; rod in-process)",
    };
    let load_s = clock.elapsed().as_secs_f64();
    let load_cpu_s = setup::thread_cpu_s() - cpu0;
    let mut case = CaseSpec::new(spec, args.chain.strain, args.chain.t_left, args.chain.t_right);
    case.path = path;
    if args.rod_cells == 0 || args.rod_cells > 100_000_000 {
        bail!("invalid rod-cells: {} (allowed: 1 to 1e8)", args.rod_cells);
    }
    case.rod_cells_max = args.rod_cells;
    case.zone_derivatives = match args.zone_derivatives.as_str() {
        "derivatives" | "fmi" => true,
        "differences" => false,
        other => bail!("invalid zone-derivatives: {other} (allowed: derivatives (alias fmi), differences)"),
    };
    let options = DriverOptions {
        scheme,
        interface_tolerance: (1e-3 * args.tolerance).clamp(1e-10, 1e-6),
        max_iterations: 200,
        steps: 1,
        heat_floor_w: case.heat_floor_w(),
    };
    // wall_time_s: the coupled run with every FMI call (instantiation,
    // set/get, doStep, state save/restore); end_to_end_s adds loading the
    // FMUs (from the unpack cache when warm; the first run of an archive
    // unpacks it, which fmu_load says)
    let c = setup::run_coupled(&case, backend, zones, options)?;
    let end_to_end_s = load_s + c.wall_time_s;
    let end_to_end_cpu_s = load_cpu_s + c.cpu_time_s;
    let unpacked_now = loads
        .iter()
        .any(|(_, r)| !matches!(r.cache, Some(hotpress_coupler::unpack_cache::CacheOutcome::Hit)) && !r.reused);
    let r = &c.result;
    let mut out = json!({
        "stress_pa": c.stress_pa,
        "heat_flow_w": c.heat_flow_w,
        "discrete_particles": r.left_particles + r.right_particles,
        "continuum_particles": r.continuum_particles,
        "zones": {"left": r.left_particles, "right": r.right_particles},
        "interface_iterations": r.interface_iterations,
        "interface_iterations_all_layouts": r.total_iterations,
        "scheme": scheme.name(),
        "zone_derivatives": args.zone_derivatives,
        "backend": backend_name,
        "error_estimate": r.estimate,
        "wall_time_s": c.wall_time_s,
        "cpu_time_s": c.cpu_time_s,
        "setup_s": c.setup_s,
        "solve_s": c.wall_time_s - c.setup_s,
        "fmu_load_s": load_s,
        "fmu_load_cpu_s": load_cpu_s,
        "fmu_load": loads.iter().map(|(k, r)| (k.to_string(), load_json(r))).collect::<serde_json::Map<_, _>>(),
        "fmu_unpacked_this_run": unpacked_now,
        "end_to_end_s": end_to_end_s,
        "end_to_end_cpu_s": end_to_end_cpu_s,
        "wall_time_with_fmu_load_s": end_to_end_s,
        "warnings": r.warnings,
    });
    // a step that ended at the interface's round-off floor is above the
    // tolerance by design: say so rather than let it read as unconverged
    let floor_steps = r.steps.iter().filter(|s| s.roundoff_floor).count();
    let floor_note = if floor_steps > 0 {
        format!("; {floor_steps} step(s) stopped at the round-off floor of the interface unknowns (the load is at round-off)")
    } else {
        String::new()
    };
    println!(
        "coupled: {} + {} particles, rod for {}; stress {:.6e} Pa, heat flow {:.6e} W; {} interface iterations ({}, {}); {:.3} s{floor_note}",
        r.left_particles,
        r.right_particles,
        r.continuum_particles,
        c.stress_pa,
        c.heat_flow_w,
        r.interface_iterations,
        scheme.name(),
        backend_name,
        c.wall_time_s
    );
    println!(
        "timing:  FMU load {:.4} s{}, components {:.4} s, solve {:.4} s; end to end {:.4} s ({:.4} s CPU)",
        load_s,
        if loads.is_empty() {
            ""
        } else if unpacked_now {
            " (unpacked now: first use of these archives)"
        } else {
            " (from the unpack cache)"
        },
        c.setup_s,
        c.wall_time_s - c.setup_s,
        end_to_end_s,
        end_to_end_cpu_s
    );
    for w in &r.warnings {
        println!("warning: {w}");
    }
    if args.check_full {
        let full = setup::run_full(&case)?;
        let e = setup::errors(&case, &c, &full);
        out["full"] = json!({"stress_pa": full.stress_pa, "heat_flow_w": full.heat_flow_w, "wall_time_s": full.wall_time_s, "cpu_time_s": full.cpu_time_s});
        out["error"] = serde_json::to_value(e)?;
        out["speedup"] = json!(full.wall_time_s / c.wall_time_s);
        out["speedup_end_to_end"] = json!(full.wall_time_s / end_to_end_s);
        out["speedup_end_to_end_cpu"] = json!(full.cpu_time_s / end_to_end_cpu_s);
        println!(
            "full:    {} particles; stress {:.6e} Pa, heat flow {:.6e} W; {:.3} s",
            case.chain.n_particles, full.stress_pa, full.heat_flow_w, full.wall_time_s
        );
        println!(
            "error:   stress {:.3e}, heat flow {:.3e}, displacement (max, / stroke) {:.3e}, temperature (max, / dT) {:.3e}",
            e.stress_rel, e.heat_flow_rel, e.displacement_max_rel, e.temperature_max_rel
        );
        if e.field_reconstructed {
            println!(
                "         (the field errors: zones and rod made again in-process at this run's interface values; its FMUs expose no field)"
            );
        }
        println!(
            "speed:   coupled is {:.1}x faster end to end ({:.1}x in CPU time; {:.1}x without loading the FMUs)",
            full.wall_time_s / end_to_end_s,
            full.cpu_time_s / end_to_end_cpu_s,
            full.wall_time_s / c.wall_time_s
        );
    }
    if let Some(p) = &args.json {
        atomic_write::write(p, serde_json::to_string_pretty(&out)?.as_bytes()).with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(())
}

fn load_json(r: &LoadReport) -> serde_json::Value {
    json!({
        "cache": match &r.cache {
            None => "off".to_string(),
            Some(CacheOutcome::Hit) => "hit".to_string(),
            Some(CacheOutcome::Unpacked) => "unpacked".to_string(),
            Some(CacheOutcome::Raced) => "raced".to_string(),
            Some(CacheOutcome::Replaced(why)) => format!("replaced ({why})"),
        },
        "reused_in_process": r.reused,
        "shared_binary": r.shared_binary,
        "hashed": r.hashed,
        "hash_s": r.hash_s,
        "unpack_s": r.unpack_s,
        "parse_s": r.parse_s,
        "dlopen_s": r.dlopen_s,
        "total_s": r.total_s,
    })
}
