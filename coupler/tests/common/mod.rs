//! Test support: builds the trivial C FMU (tests/fixtures/trivial_fmu.c)
//! with the system C compiler and packs it into FMI 2.0 / 3.0 .fmu files.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

pub const FMI2_MD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="trivial" guid="{trivial-guid}">
  <CoSimulation modelIdentifier="trivial" canGetAndSetFMUstate="true" canSerializeFMUstate="true"
                providesDirectionalDerivative="true" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="d" valueReference="3" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="4" causality="local"><Real/></ScalarVariable>
    <ScalarVariable name="fail_at" valueReference="5" causality="parameter" variability="fixed"><Real start="1e300"/></ScalarVariable>
    <ScalarVariable name="discard_at" valueReference="6" causality="parameter" variability="fixed"><Real start="1e300"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="7" causality="output" variability="discrete"><Integer/></ScalarVariable>
    <ScalarVariable name="flag" valueReference="8" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="stop_at" valueReference="9" causality="parameter" variability="fixed"><Real start="1e300"/></ScalarVariable>
    <ScalarVariable name="stall_at" valueReference="10" causality="parameter" variability="fixed"><Real start="1e300"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/><Unknown index="8"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

pub const FMI3_MD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="trivial" instantiationToken="{trivial-guid}">
  <CoSimulation modelIdentifier="trivial" canGetAndSetFMUState="true" canSerializeFMUState="true"
                providesDirectionalDerivatives="true"/>
  <ModelVariables>
    <Float64 name="u" valueReference="0" causality="input" start="0"/>
    <Float64 name="y" valueReference="1" causality="output"/>
    <Float64 name="k" valueReference="2" causality="parameter" variability="fixed" start="1"/>
    <Float64 name="d" valueReference="3" causality="parameter" variability="fixed" start="0"/>
    <Float64 name="x" valueReference="4"/>
    <Float64 name="fail_at" valueReference="5" causality="parameter" variability="fixed" start="1e300"/>
    <Float64 name="discard_at" valueReference="6" causality="parameter" variability="fixed" start="1e300"/>
    <Int32 name="n" valueReference="7" causality="output"/>
    <Boolean name="flag" valueReference="8" causality="input" start="false"/>
    <Float64 name="stall_at" valueReference="10" causality="parameter" variability="fixed" start="1e300"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="1"/><Output valueReference="7"/></ModelStructure>
</fmiModelDescription>"#;

/// A folder for this test process's artifacts.
pub fn work_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("hotpress-coupler-test-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    })
}

fn compile(source: &str, name: &str) -> PathBuf {
    let out = work_dir().join(name);
    let status = Command::new("cc")
        .args(["-shared", "-fPIC", "-O2", "-o"])
        .arg(&out)
        .arg(source)
        .status()
        .expect("a C compiler (cc) is needed for the importer tests");
    assert!(status.success(), "cc failed on {source}");
    out
}

/// The trivial FMU's shared library.
pub fn trivial_so() -> &'static Path {
    static SO: OnceLock<PathBuf> = OnceLock::new();
    SO.get_or_init(|| compile(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/trivial_fmu.c"), "trivial.so"))
}

/// A shared library with no FMI functions at all.
pub fn empty_so() -> &'static Path {
    static SO: OnceLock<PathBuf> = OnceLock::new();
    SO.get_or_init(|| {
        let src = work_dir().join("empty.c");
        std::fs::write(&src, "int hotpress_not_an_fmu = 1;\n").unwrap();
        compile(src.to_str().unwrap(), "empty.so")
    })
}

/// Packs an .fmu from (archive name, bytes) pairs.
pub fn pack(name: &str, entries: &[(&str, Vec<u8>)]) -> PathBuf {
    let path = work_dir().join(name);
    let file = std::fs::File::create(&path).unwrap();
    let mut w = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (n, data) in entries {
        w.start_file(*n, opts).unwrap();
        w.write_all(data).unwrap();
    }
    w.finish().unwrap();
    path
}

/// The trivial FMU packed for FMI `version` (2 or 3), built once per
/// process (tests run in parallel threads).
pub fn trivial_fmu(version: u8) -> PathBuf {
    static V2: OnceLock<PathBuf> = OnceLock::new();
    static V3: OnceLock<PathBuf> = OnceLock::new();
    let cell = if version == 2 { &V2 } else { &V3 };
    cell.get_or_init(|| build_trivial_fmu(version)).clone()
}

fn build_trivial_fmu(version: u8) -> PathBuf {
    let so = std::fs::read(trivial_so()).unwrap();
    match version {
        2 => pack(
            "trivial2.fmu",
            &[
                ("modelDescription.xml", FMI2_MD.as_bytes().to_vec()),
                ("binaries/linux64/trivial.so", so),
            ],
        ),
        _ => pack(
            "trivial3.fmu",
            &[
                ("modelDescription.xml", FMI3_MD.as_bytes().to_vec()),
                ("binaries/x86_64-linux/trivial.so", so),
            ],
        ),
    }
}
