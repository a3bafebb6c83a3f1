//! Sweep spec TOML; whatever is accepted stays within the sweep limits and lists its runs.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // An empty folder as the spec's folder: scenario and law entries name files that do not
    // exist, so the target reads nothing from the machine.
    static EMPTY: std::sync::LazyLock<std::path::PathBuf> = std::sync::LazyLock::new(|| {
        let dir = std::env::temp_dir().join("tomslam-fuzz-sweep-empty");
        let _ = std::fs::create_dir_all(&dir);
        dir
    });
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(spec) = tomslam::sweep::SweepSpec::from_toml_str(text, &EMPTY)
    {
        let m = spec.manifest();
        assert!(m.check().is_ok());
        assert!(!m.is_empty() && m.len() <= tomslam::sweep::MAX_RUNS);
        assert_eq!(m.run(m.len() - 1), *spec.runs().last().unwrap());
    }
});
