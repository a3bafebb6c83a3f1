//! Property tests of every input parser (hardening: the proptest twins of the fuzz
//! targets, sweep specs included): on arbitrary text, and on valid inputs with one line or field mutated, each parser
//! answers with a value or a typed error — it never panics, and whatever it accepts is finite.

use proptest::prelude::*;
use tomslam::control::Script;
use tomslam::controllers::ControllerSpec;
use tomslam::dp::law::{ControlLaw, Lookup};
use tomslam::model::Model;
use tomslam::model::fit::read_fit_rows;
use tomslam::scenario::{CORRIDOR_TOML, Scenario};
use tomslam::sweep::SweepSpec;

/// Text that looks like the inputs: digits, separators, signs, exponents, `nan`, `inf`.
fn noisy() -> impl Strategy<Value = String> {
    proptest::string::string_regex(r"[a-z0-9_.,=\[\]{}:*+\- \n\x22]{0,120}").unwrap()
}

/// A valid input with one line replaced by `text`.
fn mutate_line(valid: &str, line: usize, text: &str) -> String {
    let mut lines: Vec<&str> = valid.lines().collect();
    if !lines.is_empty() {
        let k = line % lines.len();
        lines[k] = text;
    }
    lines.join("\n")
}

/// The corridor, parsed once for all cases.
fn corridor() -> &'static Scenario {
    static CORRIDOR: std::sync::LazyLock<Scenario> = std::sync::LazyLock::new(Scenario::corridor);
    &CORRIDOR
}

fn names() -> Vec<String> {
    Scenario::corridor()
        .actions
        .iter()
        .map(|a| a.name.clone())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn scenario_toml_never_panics(line in 0usize..200, text in noisy()) {
        for input in [text.clone(), mutate_line(CORRIDOR_TOML, line, &text)] {
            if let Ok(s) = Scenario::from_toml_str(&input) {
                prop_assert!(s.d0_m().is_finite() && s.d0_m() > 0.0);
                prop_assert!(s.task.delta.is_finite() && s.task.delta > 0.0);
            }
        }
    }

    #[test]
    fn law_csv_never_panics(line in 0usize..8, text in noisy()) {
        let valid = "heading,p,d,action,value\n\
                     toward_goal,0,0,,0\ntoward_goal,0,26,fwd15,15\n\
                     toward_goal,0.015,0,,0\ntoward_goal,0.015,26,rotate,36\n\
                     toward_start,0,0,,0\ntoward_start,0,26,rotate,36\n\
                     toward_start,0.015,0,,0\ntoward_start,0.015,26,back15,15\n";
        prop_assert!(ControlLaw::read_csv(valid.as_bytes(), names(), Lookup::RoundUp).is_ok());
        let input = mutate_line(valid, line, &text);
        let _ = ControlLaw::read_csv(input.as_bytes(), names(), Lookup::RoundUp);
    }

    #[test]
    fn model_json_never_panics(cut in 0usize..2000, text in noisy()) {
        let valid = tomslam::model::paper_model().to_json();
        let cut = cut.min(valid.len());
        let cut = (0..=cut).rev().find(|&k| valid.is_char_boundary(k)).unwrap_or(0);
        for input in [text.clone(), format!("{}{}", &valid[..cut], text)] {
            if let Ok(m) = Model::from_json(&input) {
                prop_assert!(m.validate().is_ok());
            }
        }
    }

    #[test]
    fn fit_csv_never_panics(line in 0usize..4, text in noisy()) {
        let valid = "action,p_k,p_k1\nfwd15,0.001,0.002\nfwd15,0.002,0.0035\nfwd15,0.004,0.006\n";
        for input in [text.clone(), mutate_line(valid, line, &text)] {
            if let Ok((rows, _)) = read_fit_rows(input.as_bytes()) {
                prop_assert!(rows.iter().all(|r| r.p_k.is_finite() && r.p_next.is_finite()));
            }
        }
    }

    #[test]
    fn controller_script_never_panics(text in noisy()) {
        if let Ok(s) = Script::parse(&text, &Scenario::corridor().actions) {
            prop_assert!(!s.is_empty());
        }
    }

    #[test]
    fn controller_spec_never_panics(
        kind in prop::sample::select(vec!["hysteresis:", "script:", "planner:", "planner-mapped:", ""]),
        text in noisy(),
    ) {
        let spec = format!("{kind}{text}");
        if let Ok(ControllerSpec::Script(s)) = ControllerSpec::parse(&spec, corridor(), false) {
            prop_assert!(!s.is_empty());
        }
    }
}

proptest! {
    // Fewer cases: a spec that parses validates each of its variants.
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn sweep_spec_never_panics(line in 0usize..8, text in noisy()) {
        let valid = "name = \"p\"\nscenarios = [\"corridor\"]\ncontrollers = [\"hysteresis\", \"script:fwd15*2\"]\nseeds = { count = 2, first = 1 }\n[grid]\n\"robot.sigma_v_per_speed\" = [0.10, 0.13]\n";
        let empty = tempfile::tempdir().unwrap();
        for input in [text.clone(), mutate_line(valid, line, &text)] {
            if let Ok(spec) = SweepSpec::from_toml_str(&input, empty.path()) {
                let m = spec.manifest();
                prop_assert!(m.check().is_ok());
                prop_assert!(!m.is_empty() && m.len() <= tomslam::sweep::MAX_RUNS);
                let runs = spec.runs();
                prop_assert_eq!(runs.len(), m.len());
                prop_assert_eq!(&m.run(m.len() - 1), runs.last().unwrap());
            }
        }
    }
}
