//! Control-law CSV as `tomslam solve` writes it.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::sync::LazyLock;

/// The corridor's action names, parsed once (parsing the scenario per input dominated the
/// run time).
static NAMES: LazyLock<Vec<String>> = LazyLock::new(|| {
    tomslam::scenario::Scenario::corridor()
        .actions
        .iter()
        .map(|a| a.name.clone())
        .collect()
});

fuzz_target!(|data: &[u8]| {
    let _ = tomslam::dp::law::ControlLaw::read_csv(
        data,
        NAMES.clone(),
        tomslam::dp::law::Lookup::RoundUp,
    );
});
