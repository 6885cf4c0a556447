//! The solver's `log` messages on stderr, each line stamped with the wall
//! seconds since the logger was installed: a long run traced at `debug`
//! shows where its increments spend their time (`hotpress bed --log`, and
//! the scratch examples' `HP_LOG`).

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

/// Installs the stamped logger at `level`; false (and nothing changed) if
/// the process already has a logger.
pub fn install(level: log::LevelFilter) -> bool {
    let logger = Box::leak(Box::new(Stamped(Instant::now())));
    if log::set_logger(logger).is_err() {
        return false;
    }
    log::set_max_level(level);
    true
}

/// Installs the stamped logger at the level the environment variable `var`
/// names (error, warn, info, debug or trace); nothing if it is unset.
/// Panics on a level it cannot read or a second logger: it is for examples.
pub fn from_env(var: &str) {
    let Ok(level) = std::env::var(var) else { return };
    let level: log::LevelFilter = level
        .parse()
        .unwrap_or_else(|_| panic!("{var}: error, warn, info, debug or trace, got {level:?}"));
    assert!(install(level), "one logger");
}
