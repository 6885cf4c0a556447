//! Builds the FMI 2.0 logger trampoline (csrc/fmi2_logger.c): the callback
//! is variadic, which stable Rust cannot define.
fn main() {
    println!("cargo:rerun-if-changed=csrc/fmi2_logger.c");
    cc::Build::new()
        .file("csrc/fmi2_logger.c")
        .warnings(true)
        .compile("hotpress_fmi2_logger");
}
