//! The importer against a small C FMU built in the test run (both FMI
//! versions from one binary) and against hostile FMUs.

mod common;

use approx::assert_relative_eq;
use hotpress_coupler::{Error, Fmu, ImportOptions, Instance, Status};

fn load(version: u8) -> std::sync::Arc<Fmu> {
    Fmu::load(&common::trivial_fmu(version), &ImportOptions::default()).unwrap()
}

#[test]
fn steps_both_versions_with_get_set_by_name_and_reference() {
    for version in [2u8, 3] {
        let fmu = load(version);
        let mut inst = Instance::new(&fmu, "t", false).unwrap();
        inst.set_real_by_name("k", 2.0).unwrap();
        inst.setup_experiment(0.0, Some(1.0), None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        let u = inst.real_vr("u").unwrap();
        let y = inst.real_vr("y").unwrap();
        let h = 0.1;
        for i in 0..10 {
            inst.set_real(&[u], &[1.0]).unwrap();
            inst.do_step(i as f64 * h, h).unwrap();
        }
        // x' = k u = 2 for 1 s: forward Euler is exact for a constant rate.
        let mut out = [0.0];
        inst.get_real(&[y], &mut out).unwrap();
        assert_relative_eq!(out[0], 2.0, epsilon = 1e-12);
        assert_eq!(inst.get_by_name("n").unwrap(), 10.0, "v{version} step counter");
        inst.set_by_name("flag", "true").unwrap();
        assert_eq!(inst.get_by_name("flag").unwrap(), 1.0);
        let mut n = [0];
        inst.get_integer(&[7], &mut n).unwrap();
        assert_eq!(n[0], 10);
        inst.terminate().unwrap();
    }
}

#[test]
fn state_roundtrip_and_serialization() {
    for version in [2u8, 3] {
        let fmu = load(version);
        let mut inst = Instance::new(&fmu, "s", false).unwrap();
        inst.initialize(0.0, None).unwrap();
        inst.set_real_by_name("u", 1.0).unwrap();
        inst.do_step(0.0, 0.5).unwrap();
        let saved = inst.get_state().unwrap();
        let bytes = inst.serialize_state(&saved).unwrap();
        inst.do_step(0.5, 0.5).unwrap();
        assert_relative_eq!(inst.get_real_by_name("y").unwrap(), 1.0, epsilon = 1e-15);
        inst.set_state(&saved).unwrap();
        assert_relative_eq!(inst.get_real_by_name("y").unwrap(), 0.5, epsilon = 1e-15);
        inst.do_step(0.5, 0.25).unwrap();
        assert_relative_eq!(inst.get_real_by_name("y").unwrap(), 0.75, epsilon = 1e-15);
        let restored = inst.deserialize_state(&bytes).unwrap();
        inst.set_state(&restored).unwrap();
        assert_relative_eq!(inst.get_real_by_name("y").unwrap(), 0.5, epsilon = 1e-15);
        inst.free_state(saved).unwrap();
        inst.free_state(restored).unwrap();
        // A corrupt serialized state is an Error with the FMU's message.
        let err = inst.deserialize_state(&bytes[..3]).unwrap_err();
        assert!(err.to_string().contains("wrong size"), "{err}");
    }
}

#[test]
fn directional_derivative() {
    for version in [2u8, 3] {
        let fmu = load(version);
        let mut inst = Instance::new(&fmu, "d", false).unwrap();
        inst.set_real_by_name("d", 3.0).unwrap();
        inst.initialize(0.0, None).unwrap();
        let dy = inst.directional_derivative(&[1], &[0, 4], &[2.0, 0.5]).unwrap();
        // dy = d*du + dx = 3*2 + 0.5
        assert_relative_eq!(dy[0], 6.5, epsilon = 1e-15);
    }
}

#[test]
fn error_and_discard_mid_run_are_typed_with_the_fmu_log() {
    for version in [2u8, 3] {
        for (param, status) in [("fail_at", Status::Error), ("discard_at", Status::Discard)] {
            let fmu = load(version);
            let mut inst = Instance::new(&fmu, "f", false).unwrap();
            inst.set_real_by_name(param, 0.35).unwrap();
            inst.initialize(0.0, None).unwrap();
            let mut failed_at = None;
            for i in 0..10 {
                if let Err(e) = inst.do_step(i as f64 * 0.1, 0.1) {
                    failed_at = Some((i, e));
                    break;
                }
            }
            let (i, e) = failed_at.expect("the FMU must fail");
            assert_eq!(i, 4, "fails at the first step starting at t >= 0.35");
            match &e {
                Error::Fmi {
                    status: s, log, function, ..
                } => {
                    assert_eq!(*s, status);
                    assert!(function.ends_with("DoStep"));
                    assert!(log.iter().any(|l| l.contains(param)), "{log:?}");
                }
                other => panic!("{other}"),
            }
            assert!(e.to_string().contains(&format!("{param} reached")), "{e}");
        }
    }
}

#[test]
fn wrong_guid_fails_instantiation_with_log() {
    let so = std::fs::read(common::trivial_so()).unwrap();
    let md = common::FMI2_MD.replace("{trivial-guid}", "{other}");
    let p = common::pack(
        "wrong_guid.fmu",
        &[("modelDescription.xml", md.into_bytes()), ("binaries/linux64/trivial.so", so)],
    );
    let fmu = Fmu::load(&p, &ImportOptions::default()).unwrap();
    let err = Instance::new(&fmu, "g", false).err().unwrap();
    assert!(matches!(err, Error::InstantiateFailed { .. }));
    assert!(err.to_string().contains("wrong type or GUID"), "{err}");
}

#[test]
fn missing_binary_names_what_was_expected_and_found() {
    let so = std::fs::read(common::trivial_so()).unwrap();
    let p = common::pack(
        "win_only.fmu",
        &[
            ("modelDescription.xml", common::FMI2_MD.as_bytes().to_vec()),
            ("binaries/win64/trivial.dll", so),
        ],
    );
    let err = Fmu::load(&p, &ImportOptions::default()).err().unwrap();
    let msg = err.to_string();
    assert!(matches!(err, Error::MissingBinary { .. }));
    assert!(msg.contains("binaries/linux64/trivial.so") && msg.contains("win64"), "{msg}");
}

#[test]
fn wrong_platform_binary_is_a_load_error() {
    // Not an ELF shared object at all (as a Windows DLL would be here).
    let p = common::pack(
        "not_elf.fmu",
        &[
            ("modelDescription.xml", common::FMI2_MD.as_bytes().to_vec()),
            ("binaries/linux64/trivial.so", b"MZ\x90\x00 not a shared object".to_vec()),
        ],
    );
    let err = Fmu::load(&p, &ImportOptions::default()).err().unwrap();
    assert!(matches!(err, Error::Load { .. }), "{err}");
}

#[test]
fn missing_symbols_are_named() {
    let so = std::fs::read(common::empty_so()).unwrap();
    for (md, dir, first) in [
        (common::FMI2_MD, "linux64", "fmi2GetTypesPlatform"),
        (common::FMI3_MD, "x86_64-linux", "fmi3GetVersion"),
    ] {
        let p = common::pack(
            &format!("nosyms_{dir}.fmu"),
            &[
                ("modelDescription.xml", md.as_bytes().to_vec()),
                (&format!("binaries/{dir}/trivial.so"), so.clone()),
            ],
        );
        let err = Fmu::load(&p, &ImportOptions::default()).err().unwrap();
        match &err {
            Error::MissingSymbol { symbol, .. } => assert_eq!(*symbol, first),
            other => panic!("{other}"),
        }
    }
}

#[test]
fn hostile_archives_are_refused_before_loading() {
    let slip = common::pack(
        "slip.fmu",
        &[
            ("modelDescription.xml", common::FMI2_MD.as_bytes().to_vec()),
            ("../outside.txt", b"x".to_vec()),
        ],
    );
    let err = Fmu::load(&slip, &ImportOptions::default()).err().unwrap();
    assert!(matches!(err, Error::Unpack(_)), "{err}");
    assert!(!common::work_dir().parent().unwrap().join("outside.txt").exists());

    let no_md = common::pack("no_md.fmu", &[("other.xml", b"<a/>".to_vec())]);
    assert!(matches!(
        Fmu::load(&no_md, &ImportOptions::default()),
        Err(Error::NoModelDescription)
    ));

    let laughs = common::pack(
        "laughs.fmu",
        &[(
            "modelDescription.xml",
            br#"<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaaaaaaaa">]><fmiModelDescription/>"#.to_vec(),
        )],
    );
    let err = Fmu::load(&laughs, &ImportOptions::default()).err().unwrap();
    assert!(err.to_string().contains("DOCTYPE"), "{err}");

    let me_only = common::FMI2_MD.replace("<CoSimulation", "<ModelExchange");
    let p = common::pack("me_only.fmu", &[("modelDescription.xml", me_only.into_bytes())]);
    assert!(matches!(
        Fmu::load(&p, &ImportOptions::default()),
        Err(Error::NotCoSimulation { .. })
    ));
}

#[test]
fn unpacked_folder_is_removed_when_the_fmu_drops() {
    let fmu = load(2);
    let dir = fmu.dir().to_path_buf();
    assert!(dir.join("binaries/linux64/trivial.so").is_file());
    drop(fmu);
    assert!(!dir.exists());
}

#[test]
fn preload_of_a_missing_library_is_a_clear_error() {
    let opts = ImportOptions {
        preload: vec!["/nonexistent/libpython9.so".into()],
        ..Default::default()
    };
    let err = Fmu::load(&common::trivial_fmu(2), &opts).err().unwrap();
    assert!(matches!(err, Error::Preload { .. }));
    assert!(err.to_string().contains("libpython9"), "{err}");
    // A real library preloads fine.
    let opts = ImportOptions {
        preload: vec![common::empty_so().to_path_buf()],
        ..Default::default()
    };
    assert!(Fmu::load(&common::trivial_fmu(2), &opts).is_ok());
}

/// FMI 2.0 messages are printf formats with variadic arguments: the
/// importer's C trampoline expands them (before it, the log kept "%s").
#[test]
fn fmi2_log_messages_are_formatted() {
    let fmu = load(2);
    let inst = Instance::new(&fmu, "fmt", true).unwrap();
    let wide = "w".repeat(3000);
    let want = format!("[OK] logEvents: instantiated fmt: 10 variables, k = 1.5, 100% z {wide}|");
    let log = inst.log();
    assert!(
        log.contains(&want),
        "{:?}",
        log.iter().map(|l| &l[..l.len().min(120)]).collect::<Vec<_>>()
    );
    // variable references (FMI 2.0.4 section 2.1.5), after the printf
    // formatting: `#r1#` is the Real y, `#i7#` the Integer n, `#b8#` the
    // Boolean flag, `##` a `#`; no variable (`#r99#`; vr 1 is no Integer)
    // and not-references are kept as written
    let want = "[OK] logEvents: references: y from u (k = k), n, flag, # 4, unknown #r99# #i1#, not ones #q1# #r #r1";
    assert!(log.iter().any(|l| l == want), "{log:?}");
    // a message with one "%s" argument, as hotpress's FMUs send theirs
    let mut inst = Instance::new(&fmu, "f", false).unwrap();
    inst.set_real_by_name("fail_at", 0.0).unwrap();
    inst.initialize(0.0, None).unwrap();
    let e = inst.do_step(0.0, 0.1).unwrap_err();
    assert!(e.to_string().contains("fail_at reached") && !e.to_string().contains("%s"), "{e}");
}

/// With `share_binaries`, two archives with the same binary share one dlopen
/// through the cache (`LoadReport::shared_binary`), their instances stay independent, and the
/// library outlives the FMU that loaded it; another binary is loaded anew.
#[test]
fn archives_with_the_same_binary_share_one_library() {
    let root = tempfile::TempDir::new().unwrap();
    let options = ImportOptions {
        cache: Some(root.path().join("cache")),
        share_binaries: true,
        ..Default::default()
    };
    let so = std::fs::read(common::trivial_so()).unwrap();
    let md_b = common::FMI2_MD.replace("modelName=\"trivial\"", "modelName=\"trivial_b\"");
    let a = common::pack(
        "shared_a.fmu",
        &[
            ("modelDescription.xml", common::FMI2_MD.into()),
            ("binaries/linux64/trivial.so", so.clone()),
        ],
    );
    let b = common::pack(
        "shared_b.fmu",
        &[("modelDescription.xml", md_b.into()), ("binaries/linux64/trivial.so", so.clone())],
    );
    let (fa, ra) = Fmu::load_reported(&a, &options).unwrap();
    let (fb, rb) = Fmu::load_reported(&b, &options).unwrap();
    assert!(!ra.shared_binary && !ra.reused, "{ra:?}");
    assert!(rb.shared_binary && !rb.reused, "another archive, the same library: {rb:?}");
    assert_eq!(fb.md.model_name, "trivial_b");

    // y = k t for a unit input: each instance keeps its own k
    let run = |fmu: &std::sync::Arc<Fmu>, k: f64| {
        let mut inst = Instance::new(fmu, "t", false).unwrap();
        inst.set_real_by_name("k", k).unwrap();
        inst.setup_experiment(0.0, Some(1.0), None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        inst.set_by_name("u", "1").unwrap();
        inst.do_step(0.0, 0.5).unwrap();
        inst
    };
    let mut ia = run(&fa, 2.0);
    let mut ib = run(&fb, 3.0);
    assert_relative_eq!(ia.get_by_name("y").unwrap(), 1.0, epsilon = 1e-12);
    assert_relative_eq!(ib.get_by_name("y").unwrap(), 1.5, epsilon = 1e-12);
    drop(ia);
    drop(fa); // the library stays loaded for fb
    ib.do_step(0.5, 0.5).unwrap();
    assert_relative_eq!(ib.get_by_name("y").unwrap(), 3.0, epsilon = 1e-12);
    drop(ib);

    // other bytes: its own library
    let mut other = so;
    other.extend_from_slice(b"\0trailing bytes change the hash, not the ELF");
    let c = common::pack(
        "shared_c.fmu",
        &[
            ("modelDescription.xml", common::FMI2_MD.into()),
            ("binaries/linux64/trivial.so", other),
        ],
    );
    let (_fc, rc) = Fmu::load_reported(&c, &options).unwrap();
    assert!(!rc.shared_binary, "{rc:?}");

    // off (the default): the same bytes get their own library
    let d = common::pack(
        "shared_d.fmu",
        &[
            ("modelDescription.xml", common::FMI3_MD.into()),
            ("binaries/x86_64-linux/trivial.so", std::fs::read(common::trivial_so()).unwrap()),
        ],
    );
    let (_fb2, _) = Fmu::load_reported(&b, &options).unwrap();
    let (_fd, rd) = Fmu::load_reported(
        &d,
        &ImportOptions {
            share_binaries: false,
            ..options.clone()
        },
    )
    .unwrap();
    assert!(!rd.shared_binary, "{rd:?}");
}
