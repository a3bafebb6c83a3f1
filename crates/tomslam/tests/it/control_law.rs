//! The DP control law as a closed-loop controller: it only ever answers with an action the
//! heading allows, over the whole state space, including states outside the law's table.

use proptest::prelude::*;
use std::sync::{Arc, OnceLock};
use tomslam::action::Heading;
use tomslam::control::{Controller, DecisionContext, LawController};
use tomslam::dp::Problem;
use tomslam::dp::certified::{SolveOptions, solve_certified};
use tomslam::dp::law::ControlLaw;
use tomslam::ekf::EkfSlam;
use tomslam::geometry::Pose2;
use tomslam::model::Model;
use tomslam::scenario::Scenario;

/// The paper preset's certified law, solved once for all cases.
fn law() -> Arc<ControlLaw> {
    static LAW: OnceLock<Arc<ControlLaw>> = OnceLock::new();
    LAW.get_or_init(|| {
        let problem =
            Problem::from_model(Model::preset("paper").unwrap(), None, None, None).unwrap();
        let sol = solve_certified(
            &problem,
            &SolveOptions {
                n_p: 300,
                n_d: None,
            },
        )
        .unwrap();
        Arc::new(sol.control_law(&problem))
    })
    .clone()
}

fn controller(scenario: &Scenario) -> LawController {
    let law = law();
    let speeds: Vec<f64> = scenario.actions.iter().map(|a| a.delta_d_m()).collect();
    LawController::new(
        law,
        &scenario.actions,
        Arc::new(move |i, _| -speeds[i]),
        "paper law",
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]
    #[test]
    fn law_controller_answers_only_with_allowed_actions(
        facing_goal in any::<bool>(),
        p in -0.001f64..0.05,
        d in -1.0f64..40.0,
    ) {
        let scenario = Scenario::corridor();
        let mut c = controller(&scenario);
        let filter = EkfSlam::new(Pose2::new(0.0, 0.0, 0.0), nalgebra::Matrix3::zeros());
        let heading = if facing_goal { Heading::TowardGoal } else { Heading::TowardStart };
        let ctx = DecisionContext {
            step: 0,
            time_s: 0.0,
            p,
            d_m: d,
            d0_m: 26.0,
            leg: 0,
            heading,
            delta: 0.015,
            actions: &scenario.actions,
            filter: &filter,
            gate: tomslam::ekf::gate::FusionGate::empty(),
        };
        let i = c.choose(&ctx).unwrap();
        prop_assert!(scenario.actions[i].allowed(heading), "{} while {heading:?}", scenario.actions[i].name);
    }
}

#[test]
fn law_controller_follows_the_law_where_it_has_an_action() {
    let scenario = Scenario::corridor();
    let mut c = controller(&scenario);
    let filter = EkfSlam::new(Pose2::new(0.0, 0.0, 0.0), nalgebra::Matrix3::zeros());
    let ctx = DecisionContext {
        step: 0,
        time_s: 0.0,
        p: 0.0,
        d_m: 26.0,
        d0_m: 26.0,
        leg: 0,
        heading: Heading::TowardGoal,
        delta: 0.015,
        actions: &scenario.actions,
        filter: &filter,
        gate: tomslam::ekf::gate::FusionGate::empty(),
    };
    // The paper preset's optimal plan from the start begins with fwd15 (see tests/it/dp_paper.rs).
    let i = c.choose(&ctx).unwrap();
    assert_eq!(scenario.actions[i].name, "fwd15");
    assert_eq!(c.decided_by(), None);
    // Beyond δ the law has no action: recovery turns the robot back, and says so.
    let ctx = DecisionContext { p: 0.02, ..ctx };
    let i = c.choose(&ctx).unwrap();
    assert!(scenario.actions[i].is_rotation());
    assert_eq!(c.decided_by(), Some(tomslam::control::RECOVERY));
    // Within the law's domain again, the law decides.
    c.choose(&DecisionContext { p: 0.0, ..ctx }).unwrap();
    assert_eq!(c.decided_by(), None);
}

/// The two-regime controller asks the new-ground law at the frontier and the revisit law
/// behind it, tracks the furthest point reached, and forgets it on reset.
#[test]
fn regime_controller_switches_at_the_furthest_point_reached() {
    use tomslam::control::{NEW_GROUND, RegimeLawController};
    let scenario = Scenario::corridor();
    let mut c = RegimeLawController::new(controller(&scenario), controller(&scenario));
    let filter = EkfSlam::new(Pose2::new(0.0, 0.0, 0.0), nalgebra::Matrix3::zeros());
    let at = |d_m: f64, heading: Heading| DecisionContext {
        step: 0,
        time_s: 0.0,
        p: 0.0,
        d_m,
        d0_m: 26.0,
        leg: 0,
        heading,
        delta: 0.015,
        actions: &scenario.actions,
        filter: &filter,
        gate: tomslam::ekf::gate::FusionGate::empty(),
    };
    // At the start every forward action is new ground.
    let i = c.choose(&at(26.0, Heading::TowardGoal)).unwrap();
    assert_eq!(scenario.actions[i].name, "fwd15");
    assert_eq!(c.decided_by(), Some(NEW_GROUND));
    // The furthest point is now 10 m from the destination; 20 m away the law's fwd15 ends at
    // 17.75 m, over driven ground: the revisit law decides.
    c.choose(&at(10.0, Heading::TowardGoal)).unwrap();
    assert_eq!(c.decided_by(), Some(NEW_GROUND));
    c.choose(&at(20.0, Heading::TowardGoal)).unwrap();
    assert_eq!(c.decided_by(), None);
    // Facing the start is never new ground.
    c.choose(&at(10.0, Heading::TowardStart)).unwrap();
    assert_eq!(c.decided_by(), None);
    // After a reset the furthest point is forgotten.
    c.reset();
    c.choose(&at(20.0, Heading::TowardGoal)).unwrap();
    assert_eq!(c.decided_by(), Some(NEW_GROUND));
}
