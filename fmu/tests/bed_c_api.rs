//! The scene FMU (`hotpress_bed`) through the FMI 2 and 3 C API: it finds
//! its scene in the resources, its outputs are the library's `hotpress bed`
//! run bit for bit at the same loads, hostile calls get the statuses the
//! standard names, serialised states continue identically, threads agree,
//! and directional derivatives match finite differences of steps.

mod common;
use common::*;
use hotpress::scene::Scene;
use hotpress_fmu::bed::*;
use hotpress_fmu::fmi2::*;
use hotpress_fmu::fmi3::*;
use std::ptr::null_mut;

const SCENE: &str = "lattice_2d.toml";
const TOP: usize = 3;
const BOTTOM: usize = 2;

/// The scene's load path and the library's summary after each load step.
fn library_run(scene: &str) -> Vec<(Vec<hotpress::system::WallLoad>, usize, hotpress::analysis::BedSummary)> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes").join(scene);
    let s = Scene::from_file(&path).unwrap();
    let (_, r) = hotpress::bed::run::run::<2>(&s, |_, _| {}).unwrap();
    assert!(r.converged, "{:?}", r.error);
    let box_size = s.packing::<2>().unwrap().box_size;
    s.load_path::<2>(&box_size)
        .into_iter()
        .zip(r.steps)
        .map(|((l, inc), st)| (l, inc, st.summary))
        .collect()
}

fn set_loads2(f: &Fmu2, loads: &[hotpress::system::WallLoad]) {
    for (w, l) in loads.iter().enumerate() {
        assert_eq!(f.set_real(wall_vr(w, DISPLACEMENT), l.displacement_m), Fmi2Status::Ok);
        assert_eq!(f.set_real(wall_vr(w, TEMPERATURE), l.temperature_k), Fmi2Status::Ok);
    }
}

/// Every real output of the bed after each step of the scene's load path.
fn fmu2_run(f: &Fmu2, path: &[(Vec<hotpress::system::WallLoad>, usize, hotpress::analysis::BedSummary)]) -> Vec<Vec<f64>> {
    assert_eq!(f.init(), Fmi2Status::Ok);
    let mut out = Vec::new();
    for (k, (loads, inc, _)) in path.iter().enumerate() {
        set_loads2(f, loads);
        assert_eq!(f.set_int(VR_INCREMENTS, *inc as i32), Fmi2Status::Ok, "{:?}", f.last_log());
        assert_eq!(f.step(0.1 * k as f64, 0.1), Fmi2Status::Ok, "{:?}", f.last_log());
        out.push(outputs(f));
    }
    out
}

fn real_outputs_of(info: &hotpress_fmu::model::ModelInfo) -> Vec<u32> {
    info.variables
        .iter()
        .filter(|v| v.causality == hotpress_fmu::variables::Causality::Output && v.ty == hotpress_fmu::variables::VarType::Real)
        .map(|v| v.vr)
        .collect()
}

fn outputs(f: &Fmu2) -> Vec<f64> {
    static VRS: std::sync::OnceLock<Vec<u32>> = std::sync::OnceLock::new();
    f.reals(VRS.get_or_init(|| real_outputs_of(scene_resources(SCENE, "outputs").2)))
}

#[test]
fn the_scene_fmu_is_the_library_bed_run_bit_for_bit() {
    let path = library_run(SCENE);
    let (_dir, uri, info) = scene_resources(SCENE, "agree");
    let f = Fmu2::for_model(&token_of(info, 2), Some(&uri));
    fmu2_run(&f, &path);
    // step by step against the library: same advance calls, same operations
    let f = Fmu2::for_model(&token_of(info, 2), Some(&uri));
    assert_eq!(f.init(), Fmi2Status::Ok);
    for (k, (loads, inc, sum)) in path.iter().enumerate() {
        set_loads2(&f, loads);
        assert_eq!(f.set_int(VR_INCREMENTS, *inc as i32), Fmi2Status::Ok);
        assert_eq!(f.step(0.1 * k as f64, 0.1), Fmi2Status::Ok);
        for (w, ws) in sum.walls.iter().enumerate() {
            assert_eq!(f.real(wall_vr(w, FORCE)), ws.force_n, "step {k} wall {}", ws.name);
            assert_eq!(f.real(wall_vr(w, HEAT_FLOW)), ws.heat_w, "step {k} wall {}", ws.name);
            assert_eq!(f.real(wall_vr(w, STRESS)), ws.stress_pa, "step {k} wall {}", ws.name);
        }
        assert_eq!(f.real(VR_PACKING_FRACTION), sum.packing_fraction);
        assert_eq!(f.real(VR_COORDINATION), sum.coordination);
        assert_eq!(f.real(VR_MEAN_TEMPERATURE), sum.mean_temperature_k);
        assert_eq!(f.real(VR_HEAT_BALANCE), sum.heat_balance_w);
    }
    // the load is carried, and heat flows from the hot top to the cold bottom
    let last = &path.last().unwrap().2;
    assert!(last.walls[TOP].force_n > 0.0 && last.walls[TOP].heat_w < 0.0 && last.walls[BOTTOM].heat_w > 0.0);
}

#[test]
fn instantiate_finds_the_scene_in_the_resources_or_refuses() {
    let (dir, uri, info) = scene_resources(SCENE, "inst");
    let g = token_of(info, 2);
    // no resources: the bed's GUID is not one of the built-in models
    let (c, log) = Fmu2::try_new(&g, false);
    assert!(c.is_null());
    assert!(log.lock().unwrap().iter().any(|(s, _, m)| *s == 3 && m.contains("GUID mismatch")));
    // another scene in the resources: its GUID differs
    let (_d3, uri3, info3) = scene_resources("lattice_3d.toml", "inst3");
    assert_ne!(token_of(info3, 2), g);
    let f3 = Fmu2::for_model(&token_of(info3, 2), Some(&uri3));
    assert_eq!(f3.init(), Fmi2Status::Ok);
    // a scene that does not parse: refused with the parser's message
    let bad = std::env::temp_dir().join(format!("hotpress_fmu_test_{}_bad", std::process::id()));
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(bad.join(SCENE_FILE), "dimension = 7\n").unwrap();
    let (c, log) = unsafe {
        let log: Box<Log> = Box::new(std::sync::Mutex::new(Vec::new()));
        let uri = std::ffi::CString::new(format!("file://{}", bad.display())).unwrap();
        let c = fmi3InstantiateCoSimulation(
            c"bad".as_ptr(),
            g.as_ptr(),
            std::ffi::CString::new(bad.display().to_string()).unwrap().as_ptr(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            &*log as *const Log as *mut std::ffi::c_void,
            None,
            None,
        );
        let _ = uri;
        (c, log)
    };
    assert!(c.is_null());
    drop(log);
    // FMI 3 with the folder as a native path
    let p = std::ffi::CString::new(dir.display().to_string()).unwrap();
    let f = Fmu3::for_model(&token_of(info, 3), Some(&p));
    assert_eq!(f.init(), Fmi3Status::Ok);
    let _ = uri;
}

#[test]
fn hostile_calls_get_the_status_the_standard_names() {
    let (_dir, uri, info) = scene_resources(SCENE, "hostile");
    let f = Fmu2::for_model(&token_of(info, 2), Some(&uri));
    let top_d = wall_vr(TOP, DISPLACEMENT);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300] {
        assert_eq!(f.set_real(top_d, bad), Fmi2Status::Error);
        assert_eq!(f.set_real(wall_vr(TOP, H_WALL), bad), Fmi2Status::Error);
    }
    assert_eq!(f.set_real(wall_vr(TOP, TEMPERATURE), -1.0), Fmi2Status::Error);
    assert_eq!(f.set_int(VR_N, 21), Fmi2Status::Error, "n_particles is fixed by the scene");
    assert_eq!(f.set_int(VR_INCREMENTS, 0), Fmi2Status::Error);
    assert_eq!(f.step(0.0, 0.1), Fmi2Status::Error, "doStep before initialisation");
    assert_eq!(f.set_real(wall_vr(BOTTOM, H_WALL), 0.0), Fmi2Status::Ok, "0 insulates");
    assert_eq!(f.set_real(wall_vr(BOTTOM, H_WALL), 1e7), Fmi2Status::Ok);
    assert_eq!(f.init(), Fmi2Status::Ok);
    assert_eq!(
        f.set_real(wall_vr(TOP, H_WALL), 1e6),
        Fmi2Status::Error,
        "fixed after initialisation"
    );
    assert_eq!(f.step(0.0, 0.0), Fmi2Status::Error);
    assert_eq!(f.step(0.0, -0.1), Fmi2Status::Error);
    assert_eq!(f.step(0.0, f64::NAN), Fmi2Status::Error);
    assert_eq!(f.step(5.0, 0.1), Fmi2Status::Error, "not the FMU's time");
    // the walls would cross: an Error naming them, the bed unchanged and usable
    assert_eq!(f.set_real(top_d, 0.05), Fmi2Status::Ok);
    assert_eq!(f.step(0.0, 0.1), Fmi2Status::Error);
    assert!(f.logged("walls bottom and top would cross"), "{:?}", f.last_log());
    assert_eq!(f.set_real(top_d, 2e-4), Fmi2Status::Ok);
    assert_eq!(f.step(0.0, 0.1), Fmi2Status::Ok, "{:?}", f.last_log());
    assert!(f.real(wall_vr(TOP, FORCE)) > 0.0);
    // walls moved apart: no load, a valid answer
    assert_eq!(f.set_real(top_d, -1e-3), Fmi2Status::Ok);
    assert_eq!(f.step(0.1, 0.1), Fmi2Status::Ok, "{:?}", f.last_log());
    assert_eq!(f.real(wall_vr(TOP, FORCE)), 0.0);
    // unknown and array value references
    let mut v = 0.0;
    for vr in [999u32, ARRAY_BASE, wall_vr(7, FORCE)] {
        assert_eq!(unsafe { fmi2GetReal(f.c, &vr, 1, &mut v) }, Fmi2Status::Error);
    }
}

#[test]
fn a_serialised_state_continues_bit_for_bit_in_a_fresh_instance() {
    let path = library_run(SCENE);
    let (_dir, uri, info) = scene_resources(SCENE, "state");
    let g = token_of(info, 2);
    let a = Fmu2::for_model(&g, Some(&uri));
    assert_eq!(a.init(), Fmi2Status::Ok);
    set_loads2(&a, &path[0].0);
    assert_eq!(a.set_int(VR_INCREMENTS, 2), Fmi2Status::Ok);
    assert_eq!(a.step(0.0, 0.1), Fmi2Status::Ok);
    let bytes = unsafe {
        let mut s: Fmi2FmuState = null_mut();
        assert_eq!(fmi2GetFMUstate(a.c, &mut s), Fmi2Status::Ok);
        let mut n = 0;
        assert_eq!(fmi2SerializedFMUstateSize(a.c, s, &mut n), Fmi2Status::Ok);
        let mut buf = vec![0 as Fmi2Byte; n];
        assert_eq!(fmi2SerializeFMUstate(a.c, s, buf.as_mut_ptr(), n), Fmi2Status::Ok);
        fmi2FreeFMUstate(a.c, &mut s);
        buf
    };
    let b = Fmu2::for_model(&g, Some(&uri));
    assert_eq!(b.init(), Fmi2Status::Ok);
    unsafe {
        let mut s: Fmi2FmuState = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), bytes.len(), &mut s),
            Fmi2Status::Ok,
            "{:?}",
            b.last_log()
        );
        assert_eq!(fmi2SetFMUstate(b.c, s), Fmi2Status::Ok);
        fmi2FreeFMUstate(b.c, &mut s);
        // a truncated state is refused
        let mut t: Fmi2FmuState = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), bytes.len() - 3, &mut t),
            Fmi2Status::Error
        );
    }
    assert_eq!(outputs(&a), outputs(&b));
    for (k, f) in [&a, &b].iter().enumerate() {
        set_loads2(f, &path[1].0);
        assert_eq!(f.set_int(VR_INCREMENTS, 1), Fmi2Status::Ok);
        assert_eq!(f.step(0.1, 0.1), Fmi2Status::Ok, "instance {k}: {:?}", f.last_log());
    }
    assert_eq!(outputs(&a), outputs(&b), "restored bed continues identically");
}

#[test]
fn instances_on_threads_give_the_answers_of_one_at_a_time() {
    let path = library_run(SCENE);
    let (_dir, uri, info) = scene_resources(SCENE, "threads");
    let g = token_of(info, 2);
    let one = fmu2_run(&Fmu2::for_model(&g, Some(&uri)), &path);
    let runs: Vec<Vec<Vec<f64>>> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..4)
            .map(|_| s.spawn(|| fmu2_run(&Fmu2::for_model(&g, Some(&uri)), &path)))
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for r in runs {
        assert_eq!(r, one);
    }
}

#[test]
fn fmi3_equals_fmi2_and_exposes_the_particle_arrays() {
    let path = library_run(SCENE);
    let (dir, uri, info) = scene_resources(SCENE, "fmi3");
    let two = fmu2_run(&Fmu2::for_model(&token_of(info, 2), Some(&uri)), &path);
    let p = std::ffi::CString::new(dir.display().to_string()).unwrap();
    let f = Fmu3::for_model(&token_of(info, 3), Some(&p));
    assert_eq!(f.init(), Fmi3Status::Ok);
    let vrs = real_outputs_of(info);
    for (k, (loads, inc, _)) in path.iter().enumerate() {
        for (w, l) in loads.iter().enumerate() {
            assert_eq!(f.set_real(wall_vr(w, DISPLACEMENT), l.displacement_m), Fmi3Status::Ok);
            assert_eq!(f.set_real(wall_vr(w, TEMPERATURE), l.temperature_k), Fmi3Status::Ok);
        }
        let n = *inc as i32;
        assert_eq!(unsafe { fmi3SetInt32(f.c, &VR_INCREMENTS, 1, &n, 1) }, Fmi3Status::Ok);
        assert_eq!(f.step(0.1 * k as f64, 0.1).0, Fmi3Status::Ok);
        let got: Vec<f64> = vrs.iter().map(|v| f.real(*v)).collect();
        assert_eq!(got, two[k], "step {k}");
    }
    let mut xs = vec![0.0; 20];
    let mut ts = vec![0.0; 20];
    unsafe {
        assert_eq!(fmi3GetFloat64(f.c, &ARRAY_BASE, 1, xs.as_mut_ptr(), 20), Fmi3Status::Ok);
        assert_eq!(fmi3GetFloat64(f.c, &VR_TEMPERATURES, 1, ts.as_mut_ptr(), 20), Fmi3Status::Ok);
        assert_eq!(fmi3GetFloat64(f.c, &VR_TEMPERATURES, 1, ts.as_mut_ptr(), 19), Fmi3Status::Error);
    }
    // 4 x 5 lattice: x in (0, 8 R), temperatures between the walls' 293 K and 493 K
    assert!(xs.iter().all(|x| *x > 0.0 && *x < 8.0 * 0.004));
    assert!(ts.iter().all(|t| *t > 293.0 && *t < 493.0), "{ts:?}");
}

#[test]
fn directional_derivatives_match_finite_differences_of_steps() {
    let path = library_run(SCENE);
    let (_dir, uri, info) = scene_resources(SCENE, "dd");
    let f = Fmu2::for_model(&token_of(info, 2), Some(&uri));
    assert_eq!(f.init(), Fmi2Status::Ok);
    set_loads2(&f, &path[0].0);
    assert_eq!(f.set_int(VR_INCREMENTS, 2), Fmi2Status::Ok);
    assert_eq!(f.step(0.0, 0.1), Fmi2Status::Ok);
    let outs = [wall_vr(TOP, FORCE), wall_vr(TOP, HEAT_FLOW), wall_vr(BOTTOM, HEAT_FLOW)];
    for (known, h) in [(wall_vr(TOP, DISPLACEMENT), 4e-8), (wall_vr(TOP, TEMPERATURE), 0.2)] {
        let mut d = [0.0; 3];
        assert_eq!(
            unsafe { fmi2GetDirectionalDerivative(f.c, outs.as_ptr(), 3, &known, 1, &1.0, d.as_mut_ptr()) },
            Fmi2Status::Ok,
            "{:?}",
            f.last_log()
        );
        // central differences of full steps, rolled back with FMU states
        let mut s: Fmi2FmuState = null_mut();
        unsafe { assert_eq!(fmi2GetFMUstate(f.c, &mut s), Fmi2Status::Ok) };
        let x0 = f.real(known);
        let at = |x: f64, t: f64| {
            assert_eq!(f.set_real(known, x0 + x), Fmi2Status::Ok);
            assert_eq!(f.set_int(VR_INCREMENTS, 1), Fmi2Status::Ok);
            assert_eq!(f.step(t, 0.1), Fmi2Status::Ok, "{:?}", f.last_log());
            let y = f.reals(&outs);
            unsafe { assert_eq!(fmi2SetFMUstate(f.c, s), Fmi2Status::Ok) };
            y
        };
        let (p, m) = (at(h, 0.1), at(-h, 0.1));
        for k in 0..3 {
            let fd = (p[k] - m[k]) / (2.0 * h);
            // the FMU's step (1e-6 R or 1e-4 T) and this one differ: truncation
            // ~ (h / overlap)^2 ~ 1e-6 plus Newton noise over h; 1e-4 of the
            // largest sensitivity covers both
            let scale = d.iter().chain(&[fd]).fold(0.0f64, |a, b| a.max(b.abs()));
            assert!((d[k] - fd).abs() <= 1e-4 * scale, "d{}/d{known}: FMU {} vs FD {fd}", outs[k], d[k]);
        }
        unsafe { fmi2FreeFMUstate(f.c, &mut s) };
    }
}
