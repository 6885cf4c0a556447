//! Replays the fuzz corpus (coupler/fuzz/corpus/model_description, kept in
//! the repository) through the modelDescription reader on stable Rust, in
//! CI: every input returns, Ok or Err, and the valid ones parse. The fuzzer
//! itself runs for a fixed budget with `coupler/fuzz/run` (nightly,
//! cargo-fuzz; not in CI), which adds what it finds to the same folder.

use std::path::Path;

#[test]
fn every_corpus_input_returns_and_the_valid_ones_parse() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus/model_description");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        n += 1;
        let Ok(text) = std::str::from_utf8(&bytes) else { continue };
        let r = std::panic::catch_unwind(|| {
            hotpress_coupler::model_description::parse(text)
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
        let r = r.unwrap_or_else(|_| panic!("the reader panicked on {}", path.display()));
        let name = path.file_name().unwrap().to_string_lossy();
        if name.starts_with("hotpress_") || name.starts_with("modelDescription_") {
            assert!(r.is_ok(), "{name}: {r:?}");
        }
        if let Err(msg) = r {
            assert!(!msg.is_empty(), "{name}: an error says why");
        }
    }
    assert!(n >= 8, "the corpus has {n} inputs");
}
