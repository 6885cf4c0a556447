//! Logging through the host's callback, by the categories declared in
//! modelDescription.xml (`LogCategories`), honouring `loggingOn` and
//! `SetDebugLogging`.
//!
//! Messages with a status of Warning or worse go out whenever their category
//! is enabled (the host must learn why a call failed); informational ones
//! (solver progress, call traces) only while debug logging is on.

/// (name, description) of every category, in the order of the XML.
pub const CATEGORIES: &[(&str, &str)] = &[
    ("logStatusWarning", "Warnings: a call succeeded with a caveat"),
    (
        "logStatusDiscard",
        "A step was discarded: the solver did not converge, with its diagnosis",
    ),
    ("logStatusError", "Errors: wrong call order, bad arguments, invalid values"),
    ("logStatusFatal", "Fatal errors"),
    ("logSolver", "Per step: load increments, Newton iterations, residuals, retries"),
    ("logValidity", "Results computed outside the contact laws' validity"),
    ("logCalls", "Every FMI function call with its arguments"),
];

/// The status a message carries (the FMI status order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// Where messages go: the version's callback, wrapped by the glue.
pub type Sink = Box<dyn Fn(Level, &str, &str) + Send>;

pub struct Logger {
    logging_on: bool,
    enabled: Vec<bool>,
    sink: Option<Sink>,
}

impl Logger {
    pub fn new(logging_on: bool, sink: Option<Sink>) -> Self {
        Logger {
            logging_on,
            enabled: vec![true; CATEGORIES.len()],
            sink,
        }
    }

    /// A logger that drops everything (tests, packing).
    pub fn silent() -> Self {
        Logger::new(false, None)
    }

    /// SetDebugLogging: with no categories `on` applies to all, else to the named ones.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.logging_on = on;
            self.enabled.iter_mut().for_each(|e| *e = true);
            return Ok(());
        }
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => {
                    let known: Vec<&str> = CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(format!("unknown log category '{c}' (known: {})", known.join(", ")));
                }
            }
        }
        for i in idx {
            self.enabled[i] = on;
        }
        if on {
            self.logging_on = true;
        }
        Ok(())
    }

    fn wants(&self, level: Level, category: &str) -> bool {
        let Some(i) = CATEGORIES.iter().position(|(n, _)| *n == category) else {
            return false;
        };
        self.sink.is_some() && self.enabled[i] && (self.logging_on || level >= Level::Warning)
    }

    /// Is a message of this category wanted? (Skip formatting when not.)
    pub fn enabled(&self, category: &str) -> bool {
        self.wants(Level::Ok, category)
    }

    pub fn log(&self, level: Level, category: &str, message: &str) {
        if self.wants(level, category) {
            if let Some(s) = &self.sink {
                s(level, category, message);
            }
        }
    }

    /// A message with a status, in that status's category.
    pub fn status(&self, level: Level, message: &str) {
        let cat = match level {
            Level::Ok => "logCalls",
            Level::Warning => "logStatusWarning",
            Level::Discard => "logStatusDiscard",
            Level::Error => "logStatusError",
            Level::Fatal => "logStatusFatal",
        };
        self.log(level, cat, message);
    }

    pub fn solver(&self, message: &str) {
        self.log(Level::Ok, "logSolver", message);
    }

    pub fn validity(&self, message: &str) {
        self.log(Level::Warning, "logValidity", message);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Arc, Mutex};

    type Captured = Arc<Mutex<Vec<(Level, String)>>>;

    fn capture(on: bool) -> (Logger, Captured) {
        let got = Arc::new(Mutex::new(Vec::new()));
        let g = got.clone();
        let sink: Sink = Box::new(move |l, c, _m| g.lock().unwrap().push((l, c.to_string())));
        (Logger::new(on, Some(sink)), got)
    }

    #[test]
    fn errors_pass_without_debug_logging_but_solver_chatter_does_not() {
        let (log, got) = capture(false);
        log.solver("iterations");
        log.status(Level::Error, "bad");
        assert_eq!(got.lock().unwrap().as_slice(), &[(Level::Error, "logStatusError".to_string())]);
    }

    #[test]
    fn categories_are_switched_by_name_and_unknown_names_are_refused() {
        let (mut log, got) = capture(true);
        log.set_debug_logging(false, &["logSolver"]).unwrap();
        log.solver("x");
        log.status(Level::Warning, "w");
        assert_eq!(got.lock().unwrap().len(), 1);
        assert!(log.set_debug_logging(true, &["logNope"]).unwrap_err().contains("logNope"));
    }
}
