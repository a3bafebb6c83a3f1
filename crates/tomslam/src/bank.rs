//! A bank of error models, each with its DP law, matched online to the SLAM data (the
//! paper's Section V: "several error models … obtained from different environments", the one
//! that matches the SLAM data deciding).
//!
//! # Matching
//! Each member of the bank is a fitted model ([`Model`]) and the law solved on it. After every
//! action the closed loop has one transition `p_k → p_{k+1}` of that action; under member `m`
//! its one-step error is `e = p_{k+1} − f_m(p_k)` ([`crate::model::PMap::eval`]). The model's
//! bound `w_m(p_k)` ([`ActionModel::w_at`], by default the median of the fit's absolute
//! errors) is read as the median of `|e|` under a Laplace distribution, whose scale is then
//! `b = w / ln 2`, and the transition's log-likelihood is `−ln(2b) − |e|/b`
//! ([`transition_log_likelihood`]). A transition counts only when every member has the
//! action and a bound above 0 (a rotation's identity map with no bound tells the members
//! apart in nothing).
//!
//! The [`Matcher`] keeps the log-likelihoods of the last `window` transitions that count and
//! their sum per member. The first member is active at the start; another takes over when its
//! sum leads the active member's by more than `switch_margin` (a likelihood ratio of
//! `e^margin`): the hysteresis that keeps the choice from chattering between members that
//! explain the data about equally well. Where the active member's law has no action at
//! `(p, d)`, the first member in the bank's order whose law has one decides that step, and
//! only where none has does the active member's recovery act: a law without a value from
//! the start (or anywhere the robot is) never keeps the robot turning on the spot, where no
//! transition would ever tell the members apart.
//!
//! # The bank file
//! A TOML file names the members; relative paths are taken from the file's folder:
//! ```toml
//! window = 6            # transitions the match looks back over (default 6)
//! switch_margin = 2.0   # log-likelihood lead that switches (default 2.0)
//! [[member]]
//! name = "corridor"
//! model = "corridor/model.json"           # tomslam fit
//! law = "corridor/law/control_law.csv"    # tomslam solve on that model
//! [[member]]
//! name = "paper"
//! model = "paper/model.json"
//! law = "paper/law/control_law.csv"
//! ```
//! The controller spec `bank:FILE.toml` runs it ([`crate::controllers`]); every step records
//! the active member's name ([`crate::mission::StepRecord::decided_by`], with `: recovery`
//! where its law had no action), so a run's `steps.csv` says which model was active when and
//! its summary counts the steps of each.

use crate::control::{ControlError, Controller, DecisionContext, LawController, LegStart};
use crate::model::{ActionModel, Model};
use serde::Deserialize;
use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Arc;

/// Transitions the match looks back over, by default.
pub const DEFAULT_WINDOW: usize = 6;
/// Log-likelihood lead over the active member that switches to another, by default.
pub const DEFAULT_SWITCH_MARGIN: f64 = 2.0;
/// Most members of a bank.
pub const MAX_MEMBERS: usize = 16;
/// Longest window.
pub const MAX_WINDOW: usize = 10_000;

/// The log-likelihood of the transition `p → p_next` under `model`'s action (see the module
/// docs), or `None` where its bound at `p` is not above 0.
pub fn transition_log_likelihood(model: &ActionModel, p: f64, p_next: f64) -> Option<f64> {
    let w = model.w_at(p);
    if w <= 0.0 || !w.is_finite() {
        return None;
    }
    let b = w / std::f64::consts::LN_2;
    let e = p_next - model.p_map.eval(p);
    Some(-(2.0 * b).ln() - e.abs() / b)
}

/// The online choice of a member: windowed log-likelihood sums with hysteresis (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Matcher {
    members: usize,
    window: usize,
    switch_margin: f64,
    recent: VecDeque<Vec<f64>>,
    active: usize,
}

impl Matcher {
    /// A matcher over `members` members (at least one), the first active.
    pub fn new(members: usize, window: usize, switch_margin: f64) -> Self {
        Self {
            members: members.max(1),
            window: window.max(1),
            switch_margin,
            recent: VecDeque::new(),
            active: 0,
        }
    }

    /// The active member.
    pub fn active(&self) -> usize {
        self.active
    }

    /// Each member's sum of log-likelihoods over the window.
    pub fn scores(&self) -> Vec<f64> {
        let mut s = vec![0.0; self.members];
        for t in &self.recent {
            for (acc, l) in s.iter_mut().zip(t) {
                *acc += l;
            }
        }
        s
    }

    /// Adds one transition's log-likelihoods, one per member (ignored if the count differs
    /// or one is not finite); returns whether the active member changed.
    pub fn observe(&mut self, log_likelihoods: &[f64]) -> bool {
        if log_likelihoods.len() != self.members || log_likelihoods.iter().any(|l| !l.is_finite()) {
            return false;
        }
        if self.recent.len() == self.window {
            self.recent.pop_front();
        }
        self.recent.push_back(log_likelihoods.to_vec());
        let scores = self.scores();
        // The first of the best, so that ties keep the order of the bank.
        let best = (0..self.members).fold(0, |b, m| if scores[m] > scores[b] { m } else { b });
        if best != self.active && scores[best] - scores[self.active] > self.switch_margin {
            self.active = best;
            return true;
        }
        false
    }

    /// Forgets the transitions and makes the first member active again.
    pub fn reset(&mut self) {
        self.recent.clear();
        self.active = 0;
    }
}

/// One member of a bank: its name, its model and the controller of its law.
#[derive(Clone)]
pub struct BankMember {
    /// The name steps are marked with.
    pub name: String,
    /// The fitted model the law was solved on.
    pub model: Arc<Model>,
    /// The law's controller.
    pub law: LawController,
}

/// The bank's controller: the law of the member that best explains the recent transitions
/// decides (module docs).
#[derive(Clone)]
pub struct BankController {
    members: Vec<BankMember>,
    /// Per member, the model's action index of each scenario action (if it has one).
    to_model: Arc<Vec<Vec<Option<usize>>>>,
    matcher: Matcher,
    /// The last decision's action (scenario index) and `p`.
    previous: Option<(usize, f64)>,
    note: String,
}

impl BankController {
    /// A bank of `members` (the first active at the start) for a scenario whose actions are
    /// `actions` (their names are looked up in each model); `None` for an empty bank.
    pub fn new(
        members: Vec<BankMember>,
        actions: &[crate::action::Action],
        window: usize,
        switch_margin: f64,
    ) -> Option<Self> {
        if members.is_empty() {
            return None;
        }
        let to_model = members
            .iter()
            .map(|m| {
                actions
                    .iter()
                    .map(|a| m.model.action_index(&a.name))
                    .collect()
            })
            .collect();
        Some(Self {
            matcher: Matcher::new(members.len(), window, switch_margin),
            members,
            to_model: Arc::new(to_model),
            previous: None,
            note: String::new(),
        })
    }

    /// The members' log-likelihoods of the transition from the last decision to `p_next`, if
    /// it counts (every member has the action and a bound above 0).
    fn log_likelihoods(&self, p_next: f64) -> Option<Vec<f64>> {
        let (action, p) = self.previous?;
        self.members
            .iter()
            .zip(self.to_model.iter())
            .map(|(m, index)| {
                let i = index.get(action).copied().flatten()?;
                transition_log_likelihood(&m.model.actions[i], p, p_next)
            })
            .collect()
    }
}

impl Controller for BankController {
    fn name(&self) -> String {
        let names: Vec<&str> = self.members.iter().map(|m| m.name.as_str()).collect();
        format!("model bank ({})", names.join(", "))
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        if let Some(l) = self.log_likelihoods(ctx.p) {
            self.matcher.observe(&l);
        }
        // The active member decides where its law has an action; elsewhere the first member
        // whose law has one, and only where none has, the active member's recovery.
        let active = self.matcher.active();
        let k = if self.members[active].law.has_action(ctx) {
            active
        } else {
            (0..self.members.len())
                .find(|&k| self.members[k].law.has_action(ctx))
                .unwrap_or(active)
        };
        let member = &mut self.members[k];
        let chosen = member.law.choose(ctx)?;
        self.note = match member.law.decided_by() {
            Some(n) => format!("{}: {n}", member.name),
            None => member.name.clone(),
        };
        self.previous = Some((chosen, ctx.p));
        Ok(chosen)
    }

    fn decided_by(&self) -> Option<&str> {
        (!self.note.is_empty()).then_some(self.note.as_str())
    }

    fn reset(&mut self) {
        self.matcher.reset();
        self.previous = None;
        self.note.clear();
        for m in &mut self.members {
            m.law.reset();
        }
    }

    fn start_leg(&mut self, leg: &LegStart) {
        for m in &mut self.members {
            m.law.start_leg(leg);
        }
    }
}

/// A bank file as written (module docs).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BankFile {
    /// Transitions the match looks back over.
    #[serde(default = "default_window")]
    pub window: usize,
    /// Log-likelihood lead that switches.
    #[serde(default = "default_switch_margin")]
    pub switch_margin: f64,
    /// The members, the first active at the start.
    #[serde(default)]
    pub member: Vec<BankEntry>,
}

fn default_window() -> usize {
    DEFAULT_WINDOW
}

fn default_switch_margin() -> f64 {
    DEFAULT_SWITCH_MARGIN
}

/// One member as written in a bank file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BankEntry {
    /// Its name.
    pub name: String,
    /// Its model's JSON file (`tomslam fit`).
    pub model: PathBuf,
    /// Its law's CSV file (`tomslam solve` on that model).
    pub law: PathBuf,
}

impl BankFile {
    /// Parses and checks a bank file's text: 1 to [`MAX_MEMBERS`] members with distinct,
    /// non-empty names, a window of 1 to [`MAX_WINDOW`], a finite margin of at least 0.
    ///
    /// # Errors
    /// A message naming the field (`member[2].name`, `window`…) and what would be valid.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bank: Self = toml::from_str(text).map_err(|e| e.to_string().trim().to_owned())?;
        if bank.member.is_empty() || bank.member.len() > MAX_MEMBERS {
            return Err(format!(
                "member: {} members; give 1 to {MAX_MEMBERS} [[member]] tables",
                bank.member.len()
            ));
        }
        if !(1..=MAX_WINDOW).contains(&bank.window) {
            return Err(format!(
                "window = {}: give 1 to {MAX_WINDOW} transitions",
                bank.window
            ));
        }
        if !bank.switch_margin.is_finite() || bank.switch_margin < 0.0 {
            return Err(format!(
                "switch_margin = {}: give a finite log-likelihood lead of at least 0",
                bank.switch_margin
            ));
        }
        for (i, m) in bank.member.iter().enumerate() {
            if m.name.trim().is_empty() {
                return Err(format!("member[{i}].name: give a name"));
            }
            if bank.member[..i].iter().any(|o| o.name == m.name) {
                return Err(format!(
                    "member[{i}].name = {:?}: names must be distinct",
                    m.name
                ));
            }
        }
        Ok(bank)
    }
}
