//! Control-law CSV as `tomslam solve` writes it.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let names = tomslam::scenario::Scenario::corridor()
        .actions
        .iter()
        .map(|a| a.name.clone())
        .collect();
    let _ = tomslam::dp::law::ControlLaw::read_csv(data, names, tomslam::dp::law::Lookup::RoundUp);
});
