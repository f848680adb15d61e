//! A short description of the machine a benchmark ran on.

/// The CPU model and core count (from `/proc/cpuinfo` where it exists), and how many of the
/// cores the process may use when that is fewer (e.g. under `taskset`):
/// `"AMD EPYC 7B13 (2 cores)"`, `"AMD EPYC 7B13 (2 cores, 1 available)"`.
pub fn machine_description() -> String {
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let model = cpu_model(&info).unwrap_or_else(|| std::env::consts::ARCH.to_owned());
    let available = std::thread::available_parallelism().map_or(1, usize::from);
    let cores = info
        .lines()
        .filter(|line| line.starts_with("processor"))
        .count()
        .max(available);
    let plural = if cores == 1 { "" } else { "s" };
    if available < cores {
        format!("{model} ({cores} core{plural}, {available} available)")
    } else {
        format!("{model} ({cores} core{plural})")
    }
}

/// The first `model name` of a `/proc/cpuinfo` text.
fn cpu_model(cpuinfo: &str) -> Option<String> {
    cpuinfo.lines().find_map(|line| {
        let (key, value) = line.split_once(':')?;
        (key.trim() == "model name").then(|| value.split_whitespace().collect::<Vec<_>>().join(" "))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_model_name_is_read_from_cpuinfo() {
        let info = "processor\t: 0\nmodel name\t: Example  CPU @ 2.0GHz\nflags\t: fpu\n";
        assert_eq!(cpu_model(info).as_deref(), Some("Example CPU @ 2.0GHz"));
        assert_eq!(cpu_model("flags: fpu"), None);
        assert!(machine_description().contains("core"));
    }
}
