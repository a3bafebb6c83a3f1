//! Scenario TOML: parse and validate; whatever is accepted is finite.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(s) = tomslam::scenario::Scenario::from_toml_str(text)
    {
        assert!(s.d0_m().is_finite() && s.task.delta.is_finite());
    }
});
