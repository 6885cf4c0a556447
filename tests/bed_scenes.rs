//! Scene files: the examples parse and run; bad scenes give clear errors
//! naming the key (and line), the particle, or the allowed range.

use hotpress::scene::Scene;

fn err(text: &str) -> String {
    match Scene::from_toml(text, "bad.toml").and_then(|s| s.bed::<2>().map(|_| ())) {
        Ok(()) => panic!("accepted a bad scene:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const GOOD: &str = r#"
dimension = 2
materials = ["ss304"]
[particles]
kind = "lattice"
lattice = "square"
counts = [3, 3]
radius_m = 0.004
"#;

#[test]
fn example_scenes_parse() {
    for f in std::fs::read_dir("examples/scenes").unwrap() {
        let p = f.unwrap().path();
        let s = Scene::from_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(s.dimension == 2 || s.dimension == 3);
    }
    Scene::from_toml(GOOD, "good.toml").unwrap().bed::<2>().unwrap();
}

#[test]
fn unknown_keys_and_wrong_types_name_the_key_and_line() {
    let e = err(&GOOD.replace("radius_m = 0.004", "radius_m = 0.004\nradus = 3"));
    // the key's own line (9), not the [particles] header's (4)
    assert!(e.contains("radus") && e.contains("line 9"), "{e}");
    let e = err(&GOOD.replace("dimension = 2", "dimension = \"two\""));
    assert!(e.contains("dimension") || e.contains("line 2"), "{e}");
    assert!(e.contains("line 2"), "{e}");
    let e = err(&format!("{GOOD}\n[walls.roof]\nthermal = \"insulated\"\n"));
    assert!(e.contains("roof") && e.contains("top"), "{e}");
    let e = err(&format!("{GOOD}\n[walls.top]\nthermal = \"warm\"\n"));
    assert!(e.contains("warm") && e.contains("line"), "{e}");
}

#[test]
fn unknown_material_and_empty_bed_are_rejected() {
    let e = err(&GOOD.replace("[\"ss304\"]", "[\"unobtainium\"]"));
    assert!(e.contains("unobtainium") && e.contains("ss304"), "{e}");
    let e = err(&GOOD.replace("materials = [\"ss304\"]", "materials = []"));
    assert!(e.contains("materials"), "{e}");
    let dep = r#"
dimension = 2
materials = ["ss304"]
[particles]
kind = "deposition"
count = 0
width_m = [0.1]
seed = 1
sizes = { kind = "monodisperse", radius_m = 0.004 }
"#;
    let e = err(dep);
    assert!(e.contains("count") && e.contains("1 to"), "{e}");
}

#[test]
fn overlapping_and_outside_particles_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, body: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let scene = |csv: &std::path::Path| {
        format!(
            "dimension = 2\nmaterials = [\"ss304\"]\n[particles]\nkind = \"csv\"\npath = \"{}\"\nbox_m = [0.1, 0.1]\n",
            csv.display()
        )
    };
    let over = write("over.csv", "x_m,y_m,radius_m\n0.01,0.01,0.004\n0.015,0.01,0.004\n");
    let e = err(&scene(&over));
    assert!(e.contains("overlap") && e.contains("particles 0 and 1"), "{e}");
    let out = write("out.csv", "x_m,y_m,radius_m\n0.01,0.01,0.004\n0.2,0.01,0.004\n");
    let e = err(&scene(&out));
    assert!(e.contains("particle 1") && e.contains("inside the box"), "{e}");
    let mat = write("mat.csv", "x_m,y_m,radius_m,material\n0.01,0.01,0.004,3\n");
    let e = err(&scene(&mat));
    assert!(e.contains("particle 0 material"), "{e}");
    let bad = write("bad.csv", "x_m,y_m,radius_m\n0.01,abc,0.004\n");
    let e = err(&scene(&bad));
    assert!(e.contains("line 2") && e.contains("y_m"), "{e}");
}
