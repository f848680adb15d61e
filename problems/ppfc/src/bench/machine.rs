//! A short description of the machine a benchmark ran on.

/// The CPU model (from `/proc/cpuinfo` where it exists) and the number of cores available to
/// the process, e.g. `"AMD EPYC 7B13 (2 cores)"`.
pub fn machine_description() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| cpu_model(&info))
        .unwrap_or_else(|| std::env::consts::ARCH.to_owned());
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    format!(
        "{model} ({cores} core{})",
        if cores == 1 { "" } else { "s" }
    )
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
