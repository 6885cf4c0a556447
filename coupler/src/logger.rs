//! Host-side logging: the callbacks an FMU calls with its messages. Each
//! instance owns a `LogSink` whose address is the FMU's component /
//! instance environment; messages go to the `log` crate and into a bounded
//! buffer that is attached to errors.

use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// How many recent messages are kept per instance.
const KEEP: usize = 200;

/// `repr(C)` with `push_c` first: the FMI 2.0 trampoline (csrc/fmi2_logger.c)
/// reads that field from the environment pointer to hand back the formatted text.
#[repr(C)]
pub struct LogSink {
    push_c: unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char),
    pub instance_name: String,
    records: Mutex<VecDeque<String>>,
    /// Messages pushed so far: a reader's mark for [`LogSink::since`].
    pushed: AtomicUsize,
}

impl LogSink {
    pub fn new(instance_name: &str) -> LogSink {
        LogSink {
            push_c: fmi3_log_message,
            instance_name: instance_name.to_string(),
            records: Mutex::new(VecDeque::new()),
            pushed: AtomicUsize::new(0),
        }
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
    /// (`fmi3_log_message`, which has the same parameters once formatted).
    pub fn hotpress_coupler_fmi2_logger(
        env: *mut c_void,
        instance_name: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// FMI 3.0 logMessage callback, and the FMI 2.0 trampoline's sink. No panic
/// may unwind into C, hence `catch_unwind`.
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
