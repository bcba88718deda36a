//! How much more memory this process may take: the least of what the machine has
//! available (`MemAvailable`), what its address-space limit leaves (`RLIMIT_AS`, the
//! `ulimit -v` that batch schedulers set), and what its cgroup's `memory.max` leaves.
//! Meshes, textures and posters are checked against it before they are allocated, so
//! that a limit is an error that says what was needed, not an abort.

/// Bytes this process may still allocate, and which limit says so ("that this machine
/// has available", …, to follow "N MiB"); None where nothing can be read (not Linux).
pub fn available() -> Option<(u64, &'static str)> {
    let mut best: Option<(u64, &'static str)> = None;
    let mut consider = |bytes: Option<u64>, why: &'static str| {
        if let Some(b) = bytes {
            if best.is_none_or(|(least, _)| b < least) {
                best = Some((b, why));
            }
        }
    };
    consider(mem_available(), "that this machine has available");
    consider(address_space_left(), "that the address-space limit (ulimit -v) leaves");
    consider(cgroup_left(), "that this process's cgroup memory.max leaves");
    best
}

/// `MemAvailable` from /proc/meminfo.
pub fn mem_available() -> Option<u64> {
    kb_field(&std::fs::read_to_string("/proc/meminfo").ok()?, "MemAvailable:")
}

/// RLIMIT_AS less the address space in use (`VmSize`), when a limit is set.
fn address_space_left() -> Option<u64> {
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes the struct it is given
    if unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut limit) } != 0 || limit.rlim_cur == libc::RLIM_INFINITY {
        return None;
    }
    let used = kb_field(&std::fs::read_to_string("/proc/self/status").ok()?, "VmSize:")?;
    Some((limit.rlim_cur as u64).saturating_sub(used))
}

/// The cgroup's memory.max less its memory.current (cgroup v2), or limit_in_bytes less
/// usage_in_bytes (v1), when a limit is set.
fn cgroup_left() -> Option<u64> {
    let cgroups = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let number = |p: String| std::fs::read_to_string(p).ok()?.trim().parse::<u64>().ok();
    for line in cgroups.lines() {
        let mut parts = line.splitn(3, ':');
        let (_, controllers, path) = (parts.next()?, parts.next()?, parts.next()?);
        if controllers.is_empty() {
            let dir = format!("/sys/fs/cgroup{path}");
            if let (Some(max), Some(current)) = (
                number(format!("{dir}/memory.max")),
                number(format!("{dir}/memory.current")),
            ) {
                return Some(max.saturating_sub(current));
            }
        } else if controllers.split(',').any(|c| c == "memory") {
            let dir = format!("/sys/fs/cgroup/memory{path}");
            if let (Some(max), Some(used)) = (
                number(format!("{dir}/memory.limit_in_bytes")),
                number(format!("{dir}/memory.usage_in_bytes")),
            ) {
                // v1 says "no limit" with a number near 2^63
                if max < 1 << 60 {
                    return Some(max.saturating_sub(used));
                }
            }
        }
    }
    None
}

/// `name   1234 kB` of a /proc file, in bytes.
fn kb_field(text: &str, name: &str) -> Option<u64> {
    let kb: u64 = text
        .lines()
        .find_map(|l| l.strip_prefix(name))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb << 10)
}

/// `share` of what this process may still allocate ([`available`]), in bytes and in
/// words ("half of the 739 MiB that the address-space limit (ulimit -v) leaves").
pub fn allowance(share: f64) -> Option<(u64, String)> {
    let (left, why) = available()?;
    let part = match share {
        s if s >= 1.0 => "all".to_string(),
        s if s == 0.5 => "half".to_string(),
        s => format!("{:.0}%", s * 100.0),
    };
    Some((
        (left as f64 * share) as u64,
        format!("{part} of the {} MiB {why}", left >> 20),
    ))
}

/// Why `bytes` more for `what` cannot be allocated, if they cannot: more than `share`
/// of what may still be allocated ([`allowance`]).
pub fn check(what: &str, bytes: u64, share: f64) -> Result<(), String> {
    match allowance(share) {
        Some((allowed, words)) if bytes > allowed => Err(format!(
            "{what} needs about {} MiB of memory, more than {words}",
            bytes.div_ceil(1 << 20)
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proc_fields_parse() {
        assert_eq!(
            kb_field("MemTotal: 10 kB\nMemAvailable:    2048 kB\n", "MemAvailable:"),
            Some(2 << 20)
        );
        assert_eq!(kb_field("VmSize:\t  100 kB", "VmSize:"), Some(100 << 10));
        assert_eq!(kb_field("nothing", "VmSize:"), None);
    }

    #[test]
    fn an_address_space_limit_lowers_what_is_available() {
        // in a child, so that this test process keeps its own limits
        let exe = std::env::current_exe().unwrap();
        if std::env::var_os("RASTERTOY_MEMORY_CHILD").is_some() {
            let (left, why) = available().expect("a limit");
            assert!(left < 4 << 30, "{left} from {why}");
            assert!(why.contains("ulimit -v"), "{why}");
            return;
        }
        let status = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -v 4000000 && exec {} --exact memory::tests::an_address_space_limit_lowers_what_is_available",
                exe.display()
            ))
            .env("RASTERTOY_MEMORY_CHILD", "1")
            .status()
            .unwrap();
        assert!(status.success());
    }
}
