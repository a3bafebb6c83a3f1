//! Controller specs: each form parses to its controller, and bad specs name what is wrong.

use tomslam::controllers::{ControllerSpec, SpecError};
use tomslam::scenario::Scenario;

fn parse(spec: &str) -> Result<ControllerSpec, SpecError> {
    ControllerSpec::parse(spec, &Scenario::corridor(), false)
}

#[test]
fn every_form_parses_to_its_controller() {
    assert!(matches!(
        parse("hysteresis"),
        Ok(ControllerSpec::Hysteresis(_))
    ));
    assert!(matches!(
        parse("hysteresis:0.1,0.014,0.008"),
        Ok(ControllerSpec::Hysteresis(_))
    ));
    assert!(matches!(
        parse("script:fwd10*3,rotate"),
        Ok(ControllerSpec::Script(_))
    ));
    assert!(matches!(
        parse("planner:0.0005"),
        Ok(ControllerSpec::Planner(_))
    ));
    let made = parse("script:fwd10*3,rotate").unwrap().make();
    assert!(made.name().contains("script"), "{}", made.name());
}

#[test]
fn bad_specs_say_what_is_wrong() {
    let unknown = parse("bang-bang").err().unwrap().to_string();
    assert!(
        unknown.contains("bang-bang") && unknown.contains("planner[:MARGIN]"),
        "{unknown}"
    );
    let syntax = parse("hysteresis:0.1,0.014").err().unwrap().to_string();
    assert!(syntax.contains("SPEED,UPPER,LOWER"), "{syntax}");
    let margin = parse("planner:lots").err().unwrap().to_string();
    assert!(margin.contains("planner:MARGIN"), "{margin}");
    let script = parse("script:fly*2").err().unwrap();
    assert!(matches!(script, SpecError::Control { .. }), "{script}");
    let law = parse("law:/nonexistent/law.csv").err().unwrap();
    assert!(
        matches!(law, SpecError::LawFile { .. })
            && law.to_string().contains("/nonexistent/law.csv"),
        "{law}"
    );
}

#[test]
fn a_standing_start_turns_first_then_runs_its_inner_controller() {
    let s = Scenario::paper();
    let spec = ControllerSpec::parse("standing-start:2:hysteresis", &s, false).unwrap();
    assert!(matches!(
        spec,
        ControllerSpec::StandingStart { rotations: 2, .. }
    ));
    let mut c = spec.make();
    assert!(c.name().starts_with("hysteresis("), "{}", c.name());
    let options = tomslam::mission::RunOptions {
        seed: 1,
        ..Default::default()
    };
    let log = tomslam::mission::run_mission(&s, c.as_mut(), &options).unwrap();
    assert_eq!(log.steps[0].action, "rotate");
    assert_eq!(log.steps[1].action, "rotate");
    assert_eq!(log.steps[2].action, "fwd15");
    assert_eq!(log.summary.rotations_at_start, 2);
    for (bad, says) in [
        ("standing-start:0:hysteresis", "from 1 to 100"),
        ("standing-start:two:hysteresis", "N = `two`"),
        ("standing-start:2", "standing-start:N:SPEC"),
        (
            "standing-start:2:standing-start:1:hysteresis",
            "one standing start",
        ),
    ] {
        let e = parse(bad).err().unwrap().to_string();
        assert!(e.contains(says), "{bad}: {e}");
    }
    // The inner spec's own error, naming it.
    let e = parse("standing-start:2:bang-bang")
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("bang-bang"), "{e}");
}
