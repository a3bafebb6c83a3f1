//! Controller specs (`hysteresis:…`, `script:fwd15*8,rotate,…`, `planner:…`) as the command
//! line, sweeps and the Python package take them. `law:` specs are left out: they name a file
//! to read, which is not the parser's input.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::sync::LazyLock;
use tomslam::controllers::ControllerSpec;
use tomslam::scenario::Scenario;

static CORRIDOR: LazyLock<Scenario> = LazyLock::new(Scenario::corridor);

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if text.starts_with("law") {
            return;
        }
        if let Ok(ControllerSpec::Script(s)) = ControllerSpec::parse(text, &CORRIDOR, false) {
            assert!(!s.is_empty());
        }
    }
});
