//! Error-growth model JSON; whatever is accepted validates.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(m) = tomslam::model::Model::from_json(text)
    {
        assert!(m.validate().is_ok());
    }
});
