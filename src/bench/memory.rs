//! Peak resident memory of this process (Linux), for the benchmark table.

/// VmHWM of /proc/self/status in bytes: the peak resident set so far.
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Resets the peak so the next case measures its own (Linux >= 4.0: write 5
/// to clear_refs). The peak restarts from the current resident set, so the
/// allocator first returns what the last case freed (glibc keeps freed heap
/// otherwise: the rows after a 1e6 chain read 166 MB for N = 10).
pub fn reset_peak() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only releases free memory of the process's own heap.
    unsafe {
        libc::malloc_trim(0);
    }
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}
