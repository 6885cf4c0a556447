//! modelDescription.xml snapshots (fmu/tests/snapshots/; rewrite with
//! UPDATE_SNAPSHOTS=1 after a deliberate interface change) and the rules the
//! FMI checkers look at.

use hotpress_fmu::model::models;
use hotpress_fmu::model_description::generate;

#[test]
fn model_descriptions_match_their_snapshots() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots");
    for m in models() {
        for fmi in [2, 3] {
            let (xml, token) = generate(m, fmi);
            let path = dir.join(format!("{}_fmi{fmi}.xml", m.name));
            // the token hashes the table, not the text: a document that
            // changed for the same token is a writer change without a bump
            if let Ok(old) = std::fs::read_to_string(&path) {
                let old_token = old.split('{').nth(1).and_then(|t| t.split('}').next()).unwrap_or_default();
                let same_token = format!("{{{old_token}}}") == token;
                assert!(
                    !(same_token && old != xml),
                    "{}: the document changed but its token did not; bump model_description::WRITER_REVISION",
                    path.display()
                );
            }
            if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(&path, &xml).unwrap();
            }
            let want = std::fs::read_to_string(&path).unwrap_or_else(|_| panic!("{} missing (UPDATE_SNAPSHOTS=1)", path.display()));
            assert_eq!(
                xml,
                want,
                "{} changed; if deliberate, rerun with UPDATE_SNAPSHOTS=1",
                path.display()
            );
        }
    }
}

#[test]
fn fmi2_description_follows_the_schema_rules() {
    for m in models() {
        let (xml, guid) = generate(m, 2);
        assert!(xml.contains("fmiVersion=\"2.0\""));
        assert!(xml.contains(&format!("guid=\"{guid}\"")));
        assert!(xml.contains("canNotUseMemoryManagementFunctions=\"true\""));
        // element order of fmi2ModelDescription.xsd
        let order = [
            "<CoSimulation",
            "<UnitDefinitions>",
            "<LogCategories>",
            "<DefaultExperiment",
            "<ModelVariables>",
            "<ModelStructure>",
            "<Outputs>",
            "<InitialUnknowns>",
        ];
        let pos: Vec<usize> = order.iter().map(|t| xml.find(t).unwrap_or_else(|| panic!("{t} missing"))).collect();
        assert!(pos.windows(2).all(|w| w[0] < w[1]), "element order {pos:?}");
        // 1-based indices: the first Unknown of Outputs points at an output variable
        let n_vars = xml.matches("<ScalarVariable").count();
        for cap in xml.split("<Unknown index=\"").skip(1) {
            let i: usize = cap[..cap.find('"').unwrap()].parse().unwrap();
            assert!((1..=n_vars).contains(&i));
        }
    }
}

#[test]
fn tokens_change_with_the_content_and_differ_between_versions() {
    use hotpress_fmu::model::ModelInfo;
    use hotpress_fmu::variables::{Start, Variable};
    let m = &models()[0];
    let (_, t2) = generate(m, 2);
    let (_, t3) = generate(m, 3);
    assert_ne!(t2, t3);
    assert_eq!(generate(m, 2).1, t2, "deterministic");
    assert_eq!(t2.len(), 38);
    // the token hashes the table: any field of any variable, or the
    // model's header, changes it (and the document with it)
    let with = |edit: &dyn Fn(&mut Vec<Variable>), name: &'static str| -> String {
        let mut vars = m.variables.to_vec();
        edit(&mut vars);
        let info = ModelInfo {
            name,
            description: m.description,
            variables: Box::leak(vars.into_boxed_slice()),
            create: m.create,
            default_experiment: m.default_experiment,
            context: None,
        };
        generate(&info, 2).1
    };
    assert_eq!(with(&|_| {}, m.name), t2, "a copy of the table has the same token");
    type Edit<'a> = (&'a str, &'a dyn Fn(&mut Vec<Variable>));
    let edits: [Edit; 7] = [
        ("description", &|v| v[1].description = "another"),
        ("start", &|v| v[1].start = Start::Int(11)),
        ("max", &|v| v[1].max = Some(7.0)),
        ("value reference", &|v| v[1].vr = 99),
        ("dependencies", &|v| v.last_mut().unwrap().depends_on = &[6]),
        ("order", &|v| v.swap(1, 2)),
        ("one fewer", &|v| {
            v.pop();
        }),
    ];
    for (what, edit) in edits {
        assert_ne!(with(edit, m.name), t2, "{what}");
    }
    assert_ne!(with(&|_| {}, "another_name"), t2, "model name");
}
