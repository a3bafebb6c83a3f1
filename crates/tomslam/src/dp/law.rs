//! [`ControlLaw`]: the table `u*(h, p, d)` used in the closed loop (Section III-C, Step 5).
//!
//! The table file is CSV with the header `heading,p,d,action,value`, one row per node; an
//! empty `action` and `value = inf` mark nodes without a law (the destination `d = 0`, or states
//! that cannot reach it). Numbers are written in shortest round-trip form, so a table read back
//! is identical.

use super::DpError;
use crate::action::Heading;
use serde::{Deserialize, Serialize};

/// How a continuous state is mapped to a table node.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Lookup {
    /// First node at or above `p` and `d` — the rule that keeps the certificate of
    /// [`super::certified`].
    RoundUp,
    /// Nearest node (the paper's reading; no guarantee).
    Nearest,
}

/// A control law on a grid per heading.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControlLaw {
    action_names: Vec<String>,
    p_nodes: [Vec<f64>; 2],
    d_nodes: Vec<f64>,
    lookup: Lookup,
    table: Vec<u8>,
    values: Vec<f64>,
}

const NO_ACTION: u8 = u8::MAX;

impl ControlLaw {
    /// Assembles a law from its parts, checked: `table` and `values` are indexed
    /// heading-major, then p node, then d node; per heading one action index (into
    /// `action_names`, at most 254 of them) or [`u8::MAX`] for none, and its value (not NaN).
    /// The nodes are finite and increasing, at least one p node per heading and two d nodes.
    ///
    /// # Errors
    /// [`DpError::BadLaw`], saying which part does not fit.
    pub fn new(
        action_names: Vec<String>,
        p_nodes: [Vec<f64>; 2],
        d_nodes: Vec<f64>,
        lookup: Lookup,
        table: Vec<u8>,
        values: Vec<f64>,
    ) -> Result<Self, DpError> {
        let bad = |reason: String| Err(DpError::BadLaw { reason });
        if action_names.len() >= usize::from(NO_ACTION) {
            return bad(format!(
                "{} actions; a law holds at most {}",
                action_names.len(),
                NO_ACTION - 1
            ));
        }
        let increasing =
            |v: &[f64]| v.iter().all(|x| x.is_finite()) && v.windows(2).all(|w| w[0] < w[1]);
        if d_nodes.len() < 2 || !increasing(&d_nodes) {
            return bad("the d nodes must be at least two, finite and increasing".to_owned());
        }
        for (h, ps) in p_nodes.iter().enumerate() {
            if ps.is_empty() || !increasing(ps) {
                return bad(format!(
                    "the p nodes of heading {h} must be at least one, finite and increasing"
                ));
            }
        }
        let cells = (p_nodes[0].len() + p_nodes[1].len()) * d_nodes.len();
        if table.len() != cells || values.len() != cells {
            return bad(format!(
                "{} actions and {} values for a grid of {cells} nodes",
                table.len(),
                values.len()
            ));
        }
        if let Some(k) = table
            .iter()
            .position(|&a| a != NO_ACTION && usize::from(a) >= action_names.len())
        {
            return bad(format!(
                "node {k} has action {}, but there are {} actions",
                table[k],
                action_names.len()
            ));
        }
        if let Some(k) = values.iter().position(|v| v.is_nan()) {
            return bad(format!("node {k} has the value NaN"));
        }
        Ok(Self::from_parts(
            action_names,
            p_nodes,
            d_nodes,
            lookup,
            table,
            values,
        ))
    }

    /// Assembles a law from parts the solvers built consistent (see [`Self::new`]).
    pub(crate) fn from_parts(
        action_names: Vec<String>,
        p_nodes: [Vec<f64>; 2],
        d_nodes: Vec<f64>,
        lookup: Lookup,
        table: Vec<u8>,
        values: Vec<f64>,
    ) -> Self {
        Self {
            action_names,
            p_nodes,
            d_nodes,
            lookup,
            table,
            values,
        }
    }

    fn offset(&self, h: Heading) -> usize {
        if h == Heading::TowardGoal {
            0
        } else {
            self.p_nodes[0].len() * self.d_nodes.len()
        }
    }

    fn d_tol(&self) -> f64 {
        super::grid::D_TOL_REL * (self.d_nodes[1] - self.d_nodes[0])
    }

    fn node(&self, h: Heading, p: f64, d_m: f64) -> Option<usize> {
        let ps = &self.p_nodes[h.index()];
        let (i, j) = match self.lookup {
            Lookup::RoundUp => {
                let i = ps.partition_point(|&n| n < p);
                let j = self.d_nodes.partition_point(|&n| n < d_m - self.d_tol());
                (i, j)
            }
            Lookup::Nearest => (nearest(ps, p), nearest(&self.d_nodes, d_m)),
        };
        (i < ps.len() && j < self.d_nodes.len())
            .then(|| self.offset(h) + i * self.d_nodes.len() + j)
    }

    /// The action index at a continuous state; `None` at the destination, outside the table
    /// (`p > δ` or `d > d0` under [`Lookup::RoundUp`]) or where no law exists.
    pub fn action(&self, h: Heading, p: f64, d_m: f64) -> Option<usize> {
        if d_m <= self.d_tol() {
            return None;
        }
        let k = self.node(h, p, d_m)?;
        let a = self.table[k];
        (a != NO_ACTION).then_some(a as usize)
    }

    /// The table value at the node the state maps to: under [`Lookup::RoundUp`] for a
    /// certified law, a guaranteed upper bound on the time the law takes from the state.
    pub fn value(&self, h: Heading, p: f64, d_m: f64) -> f64 {
        if d_m <= self.d_tol() {
            return 0.0;
        }
        self.node(h, p, d_m)
            .map_or(f64::INFINITY, |k| self.values[k])
    }

    /// Checks the law against a scenario's actions, `δ` and `d0`: every cell's action exists
    /// and is allowed by the cell's heading, some cell has an action, and the grid ends at
    /// `δ` (on `p`) and `d0` (on `d`), to a relative 1e-6.
    pub fn check_against(
        &self,
        actions: &[crate::action::Action],
        delta: f64,
        d0_m: f64,
    ) -> Result<(), LawMismatch> {
        let find = |name: &String| {
            actions
                .iter()
                .find(|a| &a.name == name)
                .ok_or_else(|| LawMismatch::UnknownAction(name.clone()))
        };
        let resolved = self
            .action_names()
            .iter()
            .map(find)
            .collect::<Result<Vec<_>, _>>()?;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1e-12);
        let p_max = self
            .p_nodes(Heading::TowardGoal)
            .last()
            .copied()
            .unwrap_or(0.0);
        let d_max = self.d_nodes().last().copied().unwrap_or(0.0);
        for (what, law, scenario) in [("δ", p_max, delta), ("d0", d_max, d0_m)] {
            if !close(law, scenario) {
                return Err(LawMismatch::Problem {
                    what,
                    law,
                    scenario,
                });
            }
        }
        let mut any = false;
        for h in Heading::ALL {
            for (i, &p) in self.p_nodes(h).iter().enumerate() {
                for (j, &d_m) in self.d_nodes().iter().enumerate() {
                    let Some(a) = self.node_action(h, i, j) else {
                        continue;
                    };
                    any = true;
                    if !resolved[a].allowed(h) {
                        return Err(LawMismatch::NotAllowed {
                            action: resolved[a].name.clone(),
                            heading: h,
                            p,
                            d_m,
                        });
                    }
                }
            }
        }
        if any { Ok(()) } else { Err(LawMismatch::Empty) }
    }

    /// Action names, by index.
    pub fn action_names(&self) -> &[String] {
        &self.action_names
    }
    /// p nodes for a heading.
    pub fn p_nodes(&self, h: Heading) -> &[f64] {
        &self.p_nodes[h.index()]
    }
    /// d nodes.
    pub fn d_nodes(&self) -> &[f64] {
        &self.d_nodes
    }
    /// The lookup rule.
    pub fn lookup(&self) -> Lookup {
        self.lookup
    }
    /// Node action (`None` where no law) at `(h, p node i, d node j)`.
    pub fn node_action(&self, h: Heading, i: usize, j: usize) -> Option<usize> {
        let a = self.table[self.offset(h) + i * self.d_nodes.len() + j];
        (a != NO_ACTION).then_some(a as usize)
    }
    /// Node value at `(h, i, j)`.
    pub fn node_value(&self, h: Heading, i: usize, j: usize) -> f64 {
        self.values[self.offset(h) + i * self.d_nodes.len() + j]
    }

    /// Writes the CSV table (module docs).
    ///
    /// The bytes are those of a [`csv::Writer`] given each row's fields formatted by `Display`;
    /// each distinct field is formatted and quoted once (p and d per node, names per action,
    /// values per distinct number), and the rows are assembled from those bytes.
    pub fn write_csv<W: std::io::Write>(&self, mut w: W) -> Result<(), csv::Error> {
        let mut buf = csv_fields(&LAW_COLUMNS)?.join(&b',');
        buf.push(b'\n');
        let numbers = |xs: &[f64]| -> Vec<Vec<u8>> {
            xs.iter().map(|x| x.to_string().into_bytes()).collect()
        };
        let names: Vec<&str> = self.action_names.iter().map(String::as_str).collect();
        let actions = csv_fields(&names)?;
        let headings = csv_fields(&Heading::ALL.map(heading_str))?;
        let d_text = numbers(&self.d_nodes);
        let mut values = ValueText::default();
        for h in Heading::ALL {
            let hs = &headings[h.index()][..];
            for (i, p) in numbers(&self.p_nodes[h.index()]).iter().enumerate() {
                for (j, d) in d_text.iter().enumerate() {
                    let a = self
                        .node_action(h, i, j)
                        .map_or(&[][..], |a| &actions[a][..]);
                    for field in [hs, p, d, a] {
                        buf.extend_from_slice(field);
                        buf.push(b',');
                    }
                    values.push(&mut buf, self.node_value(h, i, j));
                    buf.push(b'\n');
                }
                if buf.len() >= 1 << 16 {
                    w.write_all(&buf)?;
                    buf.clear();
                }
            }
        }
        w.write_all(&buf)?;
        w.flush()?;
        Ok(())
    }

    /// Reads a CSV table written by [`ControlLaw::write_csv`]. `action_names` fixes the index
    /// order (the model's); names in the file must be among them.
    pub fn read_csv<R: std::io::Read>(
        r: R,
        action_names: Vec<String>,
        lookup: Lookup,
    ) -> Result<Self, DpError> {
        let bad = |line: usize, reason: String| DpError::BadTable { line, reason };
        let mut rd = csv::Reader::from_reader(r);
        let header = rd.headers().map_err(|e| bad(1, e.to_string()))?;
        if header.iter().ne(LAW_COLUMNS) {
            return Err(bad(
                1,
                format!(
                    "the header is `{}`; a control law has the columns `{}` in that order (as `tomslam solve` writes them)",
                    header.iter().collect::<Vec<_>>().join(","),
                    LAW_COLUMNS.join(",")
                ),
            ));
        }
        let mut rows: [Vec<(f64, f64, u8, f64)>; 2] = [Vec::new(), Vec::new()];
        for (k, rec) in rd.records().enumerate() {
            let line = k + 2;
            let rec = rec.map_err(|e| bad(line, e.to_string()))?;
            let (h, row) = parse_row(&rec, &action_names).map_err(|reason| bad(line, reason))?;
            rows[h].push(row);
        }
        let d_nodes: Vec<f64> = {
            let mut d: Vec<f64> = rows[0].iter().map(|r| r.1).collect();
            d.sort_by(f64::total_cmp);
            d.dedup();
            d
        };
        if d_nodes.len() < 2 {
            return Err(bad(0, "needs at least 2 distinct d values".into()));
        }
        let mut p_nodes: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        let mut table = Vec::new();
        let mut values = Vec::new();
        for h in 0..2 {
            let mut r = rows[h].clone();
            r.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let mut ps: Vec<f64> = r.iter().map(|x| x.0).collect();
            ps.dedup();
            if ps.is_empty() || r.len() != ps.len() * d_nodes.len() {
                return Err(bad(
                    0,
                    format!("heading {h}: rows do not form a full p × d grid"),
                ));
            }
            for (k, x) in r.iter().enumerate() {
                if x.1 != d_nodes[k % d_nodes.len()] {
                    return Err(bad(
                        0,
                        format!("heading {h}: rows do not form a full p × d grid"),
                    ));
                }
                table.push(x.2);
                values.push(x.3);
            }
            p_nodes[h] = ps;
        }
        Ok(Self::from_parts(
            action_names,
            p_nodes,
            d_nodes,
            lookup,
            table,
            values,
        ))
    }
}

/// The columns of a control-law CSV, in order.
pub const LAW_COLUMNS: [&str; 5] = ["heading", "p", "d", "action", "value"];

/// One parsed table row: `(p, d, action, value)`.
type Cell = (f64, f64, u8, f64);

/// One CSV row `heading,p,d,action,value` as `(heading index, (p, d, action, value))`: p and d
/// finite and not negative, the value not negative (`inf` only for a cell without action).
fn parse_row(rec: &csv::StringRecord, action_names: &[String]) -> Result<(usize, Cell), String> {
    if rec.len() != 5 {
        return Err(format!("expected 5 fields, got {}", rec.len()));
    }
    let h = match &rec[0] {
        "toward_goal" => 0,
        "toward_start" => 1,
        other => return Err(format!("unknown heading `{other}`")),
    };
    let num = |s: &str, f: &str| {
        s.parse::<f64>()
            .map_err(|_| format!("{f} = `{s}` is not a number"))
    };
    let (p, d, v) = (
        num(&rec[1], "p")?,
        num(&rec[2], "d")?,
        num(&rec[4], "value")?,
    );
    for (f, x) in [("p", p), ("d", d)] {
        if !(x.is_finite() && x >= 0.0) {
            return Err(format!("{f} = {x} must be a finite number ≥ 0"));
        }
    }
    let a = if rec[3].is_empty() {
        NO_ACTION
    } else {
        action_names
            .iter()
            .position(|n| n == &rec[3])
            .ok_or_else(|| format!("unknown action `{}`", &rec[3]))? as u8
    };
    if v.is_nan() || v < 0.0 || (v.is_infinite() && a != NO_ACTION) {
        return Err(format!(
            "value = {v}: a time to the destination must be ≥ 0, and infinite only where the cell has no action"
        ));
    }
    Ok((h, (p, d, a, v)))
}

/// Why a control law does not fit a scenario ([`ControlLaw::check_against`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LawMismatch {
    /// No cell holds an action.
    #[error("the law has no action in any cell")]
    Empty,
    /// A cell holds an action its heading does not allow.
    #[error(
        "the law takes `{action}` while facing {heading} (p = {p}, d = {d_m} m), which that heading does not allow"
    )]
    NotAllowed {
        /// Action name.
        action: String,
        /// Heading of the cell.
        heading: Heading,
        /// p of the cell.
        p: f64,
        /// d of the cell (m).
        d_m: f64,
    },
    /// An action name is not in the scenario.
    #[error("the law's action `{0}` is not in the scenario")]
    UnknownAction(String),
    /// The law's grid ends at another δ or d0 than the scenario's.
    #[error("the law was solved for {what} = {law}, the scenario has {scenario}")]
    Problem {
        /// `δ` or `d0`.
        what: &'static str,
        /// The law's value (its largest grid node).
        law: f64,
        /// The scenario's value.
        scenario: f64,
    },
}

/// Each of `fields` as a [`csv::Writer`] writes it inside a record (quoted where needed): the
/// field is written in a record of two, `field,x`, and the `,x` and terminator are cut off.
fn csv_fields(fields: &[&str]) -> Result<Vec<Vec<u8>>, csv::Error> {
    fields
        .iter()
        .map(|f| {
            let mut wr = csv::Writer::from_writer(Vec::new());
            wr.write_record([*f, "x"])?;
            let mut b = wr.into_inner().map_err(|e| e.into_error())?;
            b.truncate(b.len().saturating_sub(3));
            Ok(b)
        })
        .collect()
}

/// The `Display` text of values, in a direct-mapped cache keyed by bits: a certified law's
/// values are sums of a few durations, so they take few distinct values.
struct ValueText {
    /// `(bits, len, text)`; `len = 0` marks an empty slot (no number's text is empty).
    slots: Vec<(u64, u8, [u8; 24])>,
    scratch: Vec<u8>,
}

impl Default for ValueText {
    fn default() -> Self {
        Self {
            slots: vec![(0, 0, [0; 24]); 1 << ValueText::BITS],
            scratch: Vec::new(),
        }
    }
}

impl ValueText {
    const BITS: u32 = 10;

    /// Appends the text of `v` to `buf`.
    fn push(&mut self, buf: &mut Vec<u8>, v: f64) {
        use std::io::Write as _;
        let bits = v.to_bits();
        let k = (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - Self::BITS)) as usize;
        let slot = &mut self.slots[k];
        if slot.1 > 0 && slot.0 == bits {
            buf.extend_from_slice(&slot.2[..slot.1 as usize]);
            return;
        }
        self.scratch.clear();
        // Writing to a Vec cannot fail.
        let _ = write!(self.scratch, "{v}");
        buf.extend_from_slice(&self.scratch);
        if let Some(text) = slot.2.get_mut(..self.scratch.len()) {
            text.copy_from_slice(&self.scratch);
            *slot = (bits, self.scratch.len() as u8, slot.2);
        }
    }
}

/// The heading as written in tables.
pub fn heading_str(h: Heading) -> &'static str {
    match h {
        Heading::TowardGoal => "toward_goal",
        Heading::TowardStart => "toward_start",
    }
}

fn nearest(nodes: &[f64], x: f64) -> usize {
    let k = nodes.partition_point(|&n| n < x);
    if k == 0 {
        0
    } else if k >= nodes.len() {
        nodes.len() - 1
    } else if (x - nodes[k - 1]) <= (nodes[k] - x) {
        k - 1
    } else {
        k
    }
}
