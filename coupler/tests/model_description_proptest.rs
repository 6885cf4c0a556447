//! The modelDescription reader never panics, whatever is done to a valid
//! file: byte flips, truncation, insertion of XML fragments, deletions.
//! It may return an error; it must return.

use hotpress_coupler::model_description::parse;
use proptest::prelude::*;

const VALID: &str = include_str!("fixtures/modelDescription_fmi2.xml");
const VALID3: &str = include_str!("fixtures/modelDescription_fmi3.xml");

const FRAGMENTS: &[&str] = &[
    "<",
    ">",
    "/>",
    "</ScalarVariable>",
    "<Real/>",
    "<!DOCTYPE x>",
    "&amp;",
    "&bogus;",
    "\"",
    "=",
    "<ScalarVariable name=\"z\" valueReference=\"99\">",
    "<Unknown index=\"0\"/>",
    "<![CDATA[x]]>",
    "<?pi x?>",
    "<!-- c -->",
    "\u{0}",
    "\u{feff}",
    "valueReference=\"-1\"",
    "<Float64 name=\"q\" valueReference=\"4294967296\"/>",
    "<Dimension/>",
    "index=\"999999\"",
];

fn mutate(base: &str, ops: &[(u8, usize, usize)]) -> Vec<u8> {
    let mut b = base.as_bytes().to_vec();
    for &(kind, pos, arg) in ops {
        if b.is_empty() {
            break;
        }
        let p = pos % b.len();
        match kind % 4 {
            0 => b[p] = (arg % 256) as u8,
            1 => b.truncate(p),
            2 => {
                let f = FRAGMENTS[arg % FRAGMENTS.len()].as_bytes();
                b.splice(p..p, f.iter().copied());
            }
            _ => {
                let end = (p + arg % 64).min(b.len());
                b.drain(p..end);
            }
        }
    }
    b
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn mutated_fmi2_never_panics(ops in prop::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 1..8)) {
        let bytes = mutate(VALID, &ops);
        if let Ok(text) = std::str::from_utf8(&bytes) {
            let _ = parse(text);
        }
    }

    #[test]
    fn mutated_fmi3_never_panics(ops in prop::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 1..8)) {
        let bytes = mutate(VALID3, &ops);
        let text = String::from_utf8_lossy(&bytes);
        let _ = parse(&text);
    }
}

#[test]
fn the_unmutated_fixtures_parse() {
    // Otherwise the property above would only exercise the error paths.
    assert_eq!(parse(VALID).unwrap().variables.len(), 5);
    assert_eq!(parse(VALID3).unwrap().variables.len(), 4);
}
