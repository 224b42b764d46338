//! The process's memory figures from `/proc/self/status` (Linux).

/// The value of `key` (e.g. `"VmHWM:"`) in `/proc/self/status`, in KiB; `None` where the file
/// or the key is missing.
pub fn status_kib(key: &str) -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let l = s.lines().find(|l| l.starts_with(key))?;
    l.split_whitespace().nth(1)?.parse().ok()
}

/// The resident size of this process counted page by page (`Rss:` of
/// `/proc/self/smaps_rollup`, KiB): exact, where `VmRSS` and `VmHWM` come from the kernel's
/// per-CPU counters, which may lag by a few hundred KiB. `None` where the file is missing.
pub fn exact_resident_kib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/smaps_rollup").ok()?;
    let l = s.lines().find(|l| l.starts_with("Rss:"))?;
    l.split_whitespace().nth(1)?.parse().ok()
}

/// Peak resident set size of this process so far (`VmHWM`), bytes.
pub fn peak_resident_bytes() -> Option<u64> {
    status_kib("VmHWM:").map(|k| (k * 1024.0) as u64)
}

#[cfg(test)]
mod tests {
    #[test]
    fn peak_is_at_least_a_touched_allocation() {
        let v = vec![1u8; 64 << 20];
        let peak = super::peak_resident_bytes().expect("Linux reports VmHWM");
        assert!(
            peak >= 64 << 20,
            "peak {peak} below a touched 64 MiB buffer"
        );
        assert_eq!(v.iter().map(|&b| b as usize).sum::<usize>(), 64 << 20);
    }
}
