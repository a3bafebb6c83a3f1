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
