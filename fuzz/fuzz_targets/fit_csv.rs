//! The collect / steps CSV that `tomslam fit` reads; accepted rows are finite.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok((rows, _)) = tomslam::model::fit::read_fit_rows(data) {
        assert!(
            rows.iter()
                .all(|r| r.p_k.is_finite() && r.p_next.is_finite())
        );
    }
});
