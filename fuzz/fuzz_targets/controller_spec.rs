//! Script controller specs (`fwd15*8,rotate,...`), the spec that takes free-form counts.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let actions = tomslam::scenario::Scenario::corridor().actions;
        if let Ok(s) = tomslam::control::Script::parse(text, &actions) {
            assert!(!s.is_empty());
        }
    }
});
