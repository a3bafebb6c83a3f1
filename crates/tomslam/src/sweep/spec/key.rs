//! Run keys (a run's inputs), their run ids and variant labels, and shards of a sweep.

use crate::sweep::SweepError;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// One field of a grid assignment.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Param {
    /// Dotted scenario field.
    pub field: String,
    /// Its value, as a TOML literal.
    pub value: String,
}

/// What identifies a run: its inputs and nothing else.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunKey {
    /// The scenario's name (its `name` field).
    pub scenario: String,
    /// The grid assignment, one entry per grid axis in the spec's axis order (empty without a
    /// grid).
    pub params: Vec<Param>,
    /// The controller spec, as written in the sweep spec.
    pub controller: String,
    /// The noise seed of the mission ([`crate::mission::RunOptions::seed`]).
    pub seed: u64,
}

impl RunKey {
    /// The scenario variant: the scenario's name followed by the grid assignment, e.g.
    /// `corridor robot.sigma_v_per_speed=0.1 sensor.fov_deg=170`.
    pub fn variant(&self) -> String {
        variant_label(&self.scenario, &self.params)
    }

    /// A stable id: the first 16 hexadecimal digits of the SHA-256 digest of the key's
    /// compact JSON (`{"scenario":…,"params":[{"field":…,"value":…}],"controller":…,"seed":…}`).
    pub fn run_id(&self) -> String {
        // Serialising strings, a list and an integer cannot fail; the fallback keeps the
        // function total.
        let json = serde_json::to_string(self).unwrap_or_else(|_| format!("{self:?}"));
        hex(&Sha256::digest(json.as_bytes()))[..16].to_owned()
    }
}

impl std::fmt::Display for RunKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "`{}` / `{}` / seed {}",
            self.variant(),
            self.controller,
            self.seed
        )
    }
}

pub(super) fn variant_label(scenario: &str, params: &[Param]) -> String {
    let mut s = scenario.to_owned();
    for p in params {
        s.push(' ');
        s.push_str(&p.field);
        s.push('=');
        s.push_str(&p.value);
    }
    s
}

pub(super) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// One of `count` shards of a sweep: the runs whose position in [`SweepManifest::runs`] is
/// `index` modulo `count` (round robin, so every shard gets a share of every controller and
/// variant).
///
/// [`SweepManifest::runs`]: crate::sweep::SweepManifest::runs
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// This shard, from 0.
    pub index: usize,
    /// Number of shards, at least 1.
    pub count: usize,
}

impl Shard {
    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`SweepError::BadShard`] unless `count ≥ 1` and `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, SweepError> {
        if count == 0 || index >= count {
            return Err(SweepError::BadShard {
                text: format!("{index}/{count}"),
            });
        }
        Ok(Self { index, count })
    }

    /// Parses `I/N`, e.g. `0/4`.
    ///
    /// # Errors
    /// [`SweepError::BadShard`] naming the text and the form expected.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = || SweepError::BadShard {
            text: text.to_owned(),
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse::<usize>().map_err(|_| bad())?;
        let n = n.trim().parse::<usize>().map_err(|_| bad())?;
        Self::new(i, n).map_err(|_| bad())
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
