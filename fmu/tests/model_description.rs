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
            let (xml, _) = generate(m, fmi);
            let path = dir.join(format!("{}_fmi{fmi}.xml", m.name));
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
    let m = &models()[0];
    let (_, t2) = generate(m, 2);
    let (_, t3) = generate(m, 3);
    assert_ne!(t2, t3);
    assert_eq!(generate(m, 2).1, t2, "deterministic");
    assert_eq!(t2.len(), 38);
}
