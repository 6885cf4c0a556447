#![no_main]
//! Any bytes into the modelDescription reader: it must return, Ok or Err.

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = hotpress_coupler::model_description::parse(text);
    }
});
