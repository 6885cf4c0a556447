//! The solver's `log` messages on stderr for the scratch examples, each line
//! stamped with the wall seconds since the logger was installed: a long run
//! traced at `debug` shows where its increments spend their time.

use std::time::Instant;

struct Stamped(Instant);

impl log::Log for Stamped {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        eprintln!("{:9.3} {} {}: {}", self.0.elapsed().as_secs_f64(), r.target(), r.level(), r.args());
    }
    fn flush(&self) {}
}

/// Installs the stamped logger at the level the environment variable `var`
/// names (error, warn, info, debug or trace); nothing if it is unset.
/// Panics on a level it cannot read or a second logger: it is for examples.
pub fn from_env(var: &str) {
    let Ok(level) = std::env::var(var) else { return };
    let level: log::LevelFilter = level
        .parse()
        .unwrap_or_else(|_| panic!("{var}: error, warn, info, debug or trace, got {level:?}"));
    let logger = Box::leak(Box::new(Stamped(Instant::now())));
    log::set_logger(logger).expect("one logger");
    log::set_max_level(level);
}
