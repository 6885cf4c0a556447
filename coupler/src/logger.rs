//! Host-side logging: the callbacks an FMU calls with its messages. Each
//! instance owns a `LogSink` whose address is the FMU's component /
//! instance environment; messages go to the `log` crate and into a bounded
//! buffer that is attached to errors.

use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use crate::fmu::Fmu;
use crate::model_description::VarType;

/// How many recent messages are kept per instance.
const KEEP: usize = 200;

/// `repr(C)` with `push_c` first: the FMI 2.0 trampoline (csrc/fmi2_logger.c)
/// reads that field from the environment pointer to hand back the formatted text.
#[repr(C)]
pub struct LogSink {
    push_c: unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char),
    /// FMI 2.0: the FMU whose variables `#<type><vr>#` references name.
    fmi2_variables: Option<std::sync::Arc<Fmu>>,
    pub instance_name: String,
    records: Mutex<VecDeque<String>>,
    /// Messages pushed so far: a reader's mark for [`LogSink::since`].
    pushed: AtomicUsize,
}

impl LogSink {
    pub fn new(instance_name: &str) -> LogSink {
        LogSink {
            push_c: fmi3_log_message,
            fmi2_variables: None,
            instance_name: instance_name.to_string(),
            records: Mutex::new(VecDeque::new()),
            pushed: AtomicUsize::new(0),
        }
    }

    /// The sink of an FMI 2.0 instance of `fmu`: its messages, once
    /// formatted, have their variable references expanded
    /// (`expand_fmi2_references`).
    pub fn new_fmi2(instance_name: &str, fmu: std::sync::Arc<Fmu>) -> LogSink {
        LogSink {
            push_c: fmi2_log_formatted,
            fmi2_variables: Some(fmu),
            ..LogSink::new(instance_name)
        }
    }

    /// The name of the FMI 2.0 variable of type letter `t` (r, i, b, s)
    /// and value reference `vr`; the first in modelDescription order if
    /// several alias it.
    fn fmi2_name(&self, t: char, vr: u32) -> Option<&str> {
        let fmu = self.fmi2_variables.as_ref()?;
        fmu.md
            .variables
            .iter()
            .find(|v| {
                v.value_reference == vr
                    && match t {
                        'r' => v.var_type == VarType::Real,
                        // enumerations are read and written as fmi2Integer
                        'i' => matches!(v.var_type, VarType::Integer | VarType::Enumeration),
                        'b' => v.var_type == VarType::Boolean,
                        's' => v.var_type == VarType::String,
                        _ => false,
                    }
            })
            .map(|v| v.name.as_str())
    }

    pub fn push(&self, status: c_int, category: &str, message: &str) {
        let level = match status {
            0 => log::Level::Debug,
            1 => log::Level::Warn,
            _ => log::Level::Error,
        };
        log::log!(target: "fmu", level, "[{}] {category}: {message}", self.instance_name);
        let label = match status {
            0 => "OK",
            1 => "Warning",
            2 => "Discard",
            3 => "Error",
            4 => "Fatal",
            _ => "?",
        };
        let line = if category.is_empty() {
            format!("[{label}] {message}")
        } else {
            format!("[{label}] {category}: {message}")
        };
        let mut r = self.records.lock().unwrap_or_else(|p| p.into_inner());
        if r.len() == KEEP {
            r.pop_front();
        }
        r.push_back(line);
        self.pushed.fetch_add(1, Ordering::Relaxed);
    }

    /// How many messages have been pushed so far (a mark for `since`).
    pub fn pushed(&self) -> usize {
        self.pushed.load(Ordering::Relaxed)
    }

    /// The kept messages pushed after `mark`, oldest first (at most the last KEEP).
    pub fn since(&self, mark: usize) -> Vec<String> {
        let r = self.records.lock().unwrap_or_else(|p| p.into_inner());
        let new = self.pushed().saturating_sub(mark).min(r.len());
        r.iter().skip(r.len() - new).cloned().collect()
    }

    /// A copy of the kept messages, oldest first.
    pub fn snapshot(&self) -> Vec<String> {
        let r = self.records.lock().unwrap_or_else(|p| p.into_inner());
        r.iter().cloned().collect()
    }
}

/// # Safety
/// `p` is null or a NUL-terminated string valid for the call.
unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: per the FMI contract the FMU passes C strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

extern "C" {
    /// FMI 2.0 logger (csrc/fmi2_logger.c): formats the printf-style message
    /// with vsnprintf and passes the text to the sink's `push_c`
    /// (`fmi2_log_formatted`, which expands the variable references).
    pub fn hotpress_coupler_fmi2_logger(
        env: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// Expands FMI 2.0 variable references in a log message (FMI 2.0.4
/// section 2.1.5): `#<t><vr>#`, with `t` one of r (fmi2Real), i
/// (fmi2Integer), b (fmi2Boolean), s (fmi2String), becomes the name `name`
/// gives it, and `##` becomes `#`. A reference to no variable, or text that
/// is not a reference (`#x1#`, `#r`, an unclosed `#r12`), is kept as
/// written: the message stays readable and shows what the FMU sent.
pub fn expand_fmi2_references<'a>(message: &str, name: impl Fn(char, u32) -> Option<&'a str>) -> String {
    if !message.contains('#') {
        return message.to_string();
    }
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(at) = rest.find('#') {
        out.push_str(&rest[..at]);
        let tail = &rest[at + 1..];
        if let Some(after) = tail.strip_prefix('#') {
            out.push('#');
            rest = after;
            continue;
        }
        let reference = fmi2_reference(tail);
        match reference {
            Some((t, vr, len)) => {
                match name(t, vr) {
                    Some(n) => out.push_str(n),
                    None => out.push_str(&rest[at..at + 1 + len]),
                }
                rest = &tail[len..];
            }
            None => {
                out.push('#');
                rest = tail;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The reference at the start of `tail` (the text after a `#`): its type
/// letter, value reference and length up to its closing `#`.
fn fmi2_reference(tail: &str) -> Option<(char, u32, usize)> {
    let t = tail.chars().next().filter(|t| matches!(t, 'r' | 'i' | 'b' | 's'))?;
    let body = &tail[1..];
    let digits = body.bytes().take_while(u8::is_ascii_digit).count();
    if digits == 0 || !body[digits..].starts_with('#') {
        return None;
    }
    let vr = body[..digits].parse().ok()?;
    Some((t, vr, 1 + digits + 1))
}

/// The FMI 2.0 trampoline's sink: the message is formatted already
/// (csrc/fmi2_logger.c); its variable references are expanded here.
///
/// # Safety
/// As `fmi3_log_message`; `env` is a sink made by `LogSink::new_fmi2`.
unsafe extern "C" fn fmi2_log_formatted(env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: env is the `LogSink` the instance registered and keeps
        // alive until after the instance is freed.
        let sink = unsafe { &*(env as *const LogSink) };
        let expanded = expand_fmi2_references(&unsafe { text(message) }, |t, vr| sink.fmi2_name(t, vr));
        sink.push(status, &unsafe { text(category) }, &expanded);
    });
}

/// FMI 3.0 logMessage callback (plain text: FMI 3.0 has no variable
/// references in messages). No panic may unwind into C, hence
/// `catch_unwind`.
///
/// # Safety
/// Called by the FMU: `env` is null or the instance's `LogSink`, the
/// strings are null or NUL-terminated.
pub unsafe extern "C" fn fmi3_log_message(env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: env is the `LogSink` the instance registered and keeps
        // alive until after the instance is freed.
        let sink = unsafe { &*(env as *const LogSink) };
        sink.push(status, &unsafe { text(category) }, &unsafe { text(message) });
    });
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// FMI 2.0 allocateMemory: the standard asks for calloc semantics.
///
/// # Safety
/// Plain calloc; the FMU frees the block with `fmi2_free`.
pub unsafe extern "C" fn fmi2_allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: plain libc calloc.
    unsafe { calloc(n, size) }
}

/// FMI 2.0 freeMemory.
///
/// # Safety
/// `p` is null or came from `fmi2_allocate` and is freed once.
pub unsafe extern "C" fn fmi2_free(p: *mut c_void) {
    // SAFETY: p came from fmi2_allocate (or is null).
    unsafe { free(p) }
}

#[cfg(test)]
mod tests {
    use super::expand_fmi2_references;

    fn names(t: char, vr: u32) -> Option<&'static str> {
        match (t, vr) {
            ('r', 12) => Some("body.m"),
            ('i', 0) => Some("n"),
            ('b', 3) => Some("on"),
            ('s', 4) => Some("label"),
            _ => None,
        }
    }

    #[test]
    fn references_become_names_and_double_hashes_one() {
        let e = |m: &str| expand_fmi2_references(m, names);
        // the standard's example
        assert_eq!(
            e("#r12# must be larger than zero (used in IO channel ##4)"),
            "body.m must be larger than zero (used in IO channel #4)"
        );
        assert_eq!(e("#i0#, #b3#, #s4#, #r12##r12#"), "n, on, label, body.mbody.m");
        assert_eq!(e("####"), "##");
        assert_eq!(e("no reference"), "no reference");
        assert_eq!(e(""), "");
    }

    #[test]
    fn what_is_not_a_known_reference_is_kept_as_written() {
        let e = |m: &str| expand_fmi2_references(m, names);
        for kept in [
            "#r99#",                // no such variable
            "#i12#",                // a Real's vr as an Integer
            "#x1#",                 // no such type
            "#r#",                  // no value reference
            "#r12",                 // not closed
            "#r1a#",                // not a number
            "#r99999999999999999#", // above u32
            "#",
            "a # b",
            "#é1#",
        ] {
            assert_eq!(e(kept), kept);
        }
        assert_eq!(e("#r12 #r12#"), "#r12 body.m");
    }
}
