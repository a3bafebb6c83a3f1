//! Label-setting on the reversed graph: Dijkstra for the lower bound, Knuth's min–max
//! generalisation for the upper bound, with one FIFO queue per action duration.

use super::graph::{Combine, Edges, NONE, invert, invert_ranges};
use super::residual::bellman_residual;
use crate::dp::SolverReport;
use crate::dp::Termination;
use std::collections::VecDeque;

/// "No action" in a policy table.
pub const NO_ACTION: u8 = u8::MAX;

/// One way a settled node can be the successor of other nodes: under action `action`, from
/// heading `hp` at d node `jp` (all p predecessors of the settled node there at once).
#[derive(Clone, Copy)]
struct Trigger {
    /// Internal index of `(hp, p node 0, jp)`.
    base: u32,
    /// Start of this `(action, hp, jp)` row in the counters (`Max` only).
    counter_base: u32,
    /// Offset of the action's p-predecessor CSR in [`Pass::p_off`].
    p_off_base: u32,
    action: u8,
    /// Duration class (index into the FIFO queues).
    class: u8,
}

/// State of one label-setting pass. Nodes are numbered p-fastest internally,
/// `k = (h · n_d + j) · n_p + i`, so that the predecessors of a node under one action — a
/// run of consecutive p nodes at one d node — are contiguous in memory.
struct Pass {
    n_p: usize,
    n_pd: usize,
    durations: Vec<f64>,
    value: Vec<f64>,
    policy: Vec<u8>,
    /// Knuth's counters (`Max` only), one row of `n_p` per `(action, allowed heading, d node)`:
    /// successors settled so far. Used only for successor ranges longer than
    /// [`BITS_RANGE`]; zero-initialised, so untouched rows cost nothing.
    settled: Vec<u16>,
    /// One bit per node: relaxed (settled) already. A predecessor whose successor range has
    /// at most [`BITS_RANGE`] nodes becomes available when every bit of the range is set:
    /// the same moment as its counter reaching the range's length, read from a bitmap that
    /// stays in cache instead of a counter array larger than it.
    done: Vec<u64>,
    /// Per action, the length of each p node's successor range (read for long ranges only).
    lens: Vec<u16>,
    queues: Vec<VecDeque<(u32, f64)>>,
    relaxed: u64,
    /// CSR over `(heading, d node)` of the triggers of a settled node, in the order
    /// (action, predecessor d node, predecessor heading) — the order of the edges of the
    /// reversed graph, which fixes how ties between equal labels are broken.
    trig_off: Vec<u32>,
    trigs: Vec<Trigger>,
    /// Per action, CSR over p nodes `b` of the p nodes `a` with `lo(a) ≤ b ≤ hi(a)`, each packed
    /// as `a | len << 16 | (b − lo(a)) << 24` with `len` the size of `a`'s successor range, or
    /// `a` alone (`len` 0) for a range longer than [`BITS_RANGE`].
    p_off: Vec<u32>,
    p_items: Vec<u32>,
}

/// Longest successor range whose availability is read from the [`Pass::done`] bitmap (it
/// spans at most two words); longer ranges count with [`Pass::settled`].
const BITS_RANGE: u32 = 64;

/// Whether bits `from..from + len` of `bits` are all set (`1 ≤ len ≤ 64`; `bits` has a word
/// of padding at the end).
#[inline(always)]
fn all_set(bits: &[u64], from: usize, len: u32) -> bool {
    let (w, s) = (from / 64, (from % 64) as u32);
    let ones = u64::MAX >> (64 - len);
    let first = ones << s;
    if bits[w] & first != first {
        return false;
    }
    // Past the word's end (then s > 0): the range's last s + len − 64 bits.
    s + len <= 64 || {
        let rest = ones >> (64 - s);
        bits[w + 1] & rest == rest
    }
}

impl Pass {
    /// Relaxes every edge into the just-settled node `v` of value `dv` (`MAX`: the upper pass).
    ///
    /// The arrays are borrowed as slices first: a store into a `Vec` reached through `self`
    /// could, for the compiler, change `self`'s other fields, so each iteration would reload
    /// every base pointer and length.
    #[inline(always)]
    fn relax<const MAX: bool>(&mut self, v: usize, dv: f64) {
        let n_p = self.n_p;
        let iv = v % n_p;
        let hj = v / n_p;
        let Pass {
            value,
            policy,
            settled,
            done,
            lens,
            queues,
            durations,
            trig_off,
            trigs,
            p_off,
            p_items,
            ..
        } = self;
        let (value, policy) = (&mut value[..], &mut policy[..]);
        let (p_off, p_items, lens) = (&p_off[..], &p_items[..], &lens[..]);
        if MAX {
            done[v / 64] |= 1 << (v % 64);
        }
        let done = &done[..];
        let mut relaxed = 0u64;
        let (t0, t1) = (trig_off[hj] as usize, trig_off[hj + 1] as usize);
        for tr in &trigs[t0..t1] {
            let o = tr.p_off_base as usize + iv;
            let (q0, q1) = (p_off[o] as usize, p_off[o + 1] as usize);
            if q0 == q1 {
                continue;
            }
            relaxed += (q1 - q0) as u64;
            let c = tr.class as usize;
            let cand = dv + durations[c];
            let base = tr.base as usize;
            for &item in &p_items[q0..q1] {
                let ip = (item & 0xffff) as usize;
                if MAX {
                    // Available only once its last (largest) successor is settled.
                    let len = (item >> 16) & 0xff;
                    if len == 0 {
                        let k = &mut settled[tr.counter_base as usize + ip];
                        *k += 1;
                        if *k < lens[tr.action as usize * n_p + ip] {
                            continue;
                        }
                    } else if len > 1 && !all_set(done, v - (item >> 24) as usize, len) {
                        continue;
                    }
                }
                let u = base + ip;
                // A settled node has value ≤ dv < cand (durations are > 0), so the
                // test also skips settled nodes.
                if cand < value[u] {
                    value[u] = cand;
                    policy[u] = tr.action;
                    queues[c].push_back((u as u32, cand));
                }
            }
        }
        self.relaxed += relaxed;
    }
}

/// Label-setting on the reversed graph; returns values, policy (in the public layout of
/// [`CertifiedSolution::index`]) and report.
pub(super) fn label_setting(
    n_p: usize,
    n_d: usize,
    edges: &[Edges],
    combine: Combine,
    progress: &mut dyn FnMut(usize, usize),
) -> (Vec<f64>, Vec<u8>, SolverReport) {
    let s = settle(n_p, n_d, edges, combine, progress);
    let residual = bellman_residual(n_p, n_d, edges, combine, &s.value, 0..2);
    (
        to_public(&s.value, n_p, n_d),
        to_public(&s.policy, n_p, n_d),
        s.report(residual),
    )
}

/// Values and policy of one pass in the internal layout, before the residual check.
pub(super) struct Settled {
    pub(super) value: Vec<f64>,
    pub(super) policy: Vec<u8>,
    finite: usize,
    relaxed: u64,
}

impl Settled {
    pub(super) fn report(&self, residual: f64) -> SolverReport {
        SolverReport {
            iterations: 1,
            finite_nodes: self.finite,
            edges_relaxed: self.relaxed,
            residual,
            termination: Termination::Converged,
        }
    }
}

/// Per action: its duration class, its p-predecessor CSR (packed) and its d-predecessor CSR.
struct Tables {
    durations: Vec<f64>,
    class: Vec<u8>,
    p_off: Vec<u32>,
    p_items: Vec<u32>,
    p_off_base: Vec<u32>,
    lens: Vec<u16>,
    d_inv: Vec<(Vec<u32>, Vec<u32>)>,
}

fn tables(n_p: usize, n_d: usize, edges: &[Edges]) -> Tables {
    // One FIFO queue per distinct duration: labels of one class enter in nondecreasing order.
    let mut durations: Vec<f64> = Vec::new();
    let mut class = Vec::with_capacity(edges.len());
    let mut p_off: Vec<u32> = Vec::with_capacity(edges.len() * (n_p + 1));
    let mut p_items: Vec<u32> = Vec::new();
    let mut p_off_base = Vec::with_capacity(edges.len());
    let mut lens: Vec<u16> = Vec::with_capacity(edges.len() * n_p);
    // Per action, for each d node, the d nodes (≥ 1) whose successor it is.
    let mut d_inv = Vec::with_capacity(edges.len());
    for e in edges {
        let c = durations
            .iter()
            .position(|&c| c == e.duration_s)
            .unwrap_or_else(|| {
                durations.push(e.duration_s);
                durations.len() - 1
            });
        class.push(c as u8);
        let (off, items) = invert_ranges(&e.succ_lo, &e.succ_hi, n_p);
        p_off_base.push(p_off.len() as u32);
        let shift = p_items.len() as u32;
        p_off.extend(off.iter().map(|&o| o + shift));
        let len = |a: u32| e.succ_hi[a as usize].wrapping_sub(e.succ_lo[a as usize]) + 1;
        for b in 0..n_p {
            p_items.extend(
                items[off[b] as usize..off[b + 1] as usize]
                    .iter()
                    .map(|&a| {
                        let (len, at) = (len(a), b as u32 - e.succ_lo[a as usize]);
                        if len <= BITS_RANGE {
                            a | len << 16 | at << 24
                        } else {
                            a
                        }
                    }),
            );
        }
        // Lengths fit 16 bits: the solver refuses more than u16::MAX p nodes.
        lens.extend((0..n_p as u32).map(|a| len(a) as u16));
        let mut succ_d = e.succ_d.clone();
        // d node 0 is the destination: never a source.
        succ_d[0] = NONE;
        d_inv.push(invert(&succ_d, n_d));
    }
    Tables {
        durations,
        class,
        p_off,
        p_items,
        p_off_base,
        lens,
        d_inv,
    }
}

/// The trigger CSR over `(heading, d node)` and the number of counter rows.
fn triggers(
    n_p: usize,
    n_d: usize,
    edges: &[Edges],
    combine: Combine,
    t: &Tables,
) -> (Vec<u32>, Vec<Trigger>, u32) {
    let n_pd = n_p * n_d;
    let (class, p_off_base, d_inv) = (&t.class, &t.p_off_base, &t.d_inv);
    // Counter rows: one block of n_pd per (action, allowed heading).
    let mut slot = vec![[u32::MAX; 2]; edges.len()];
    let mut n_slots = 0u32;
    for (s, e) in slot.iter_mut().zip(edges) {
        for (sh, _) in s.iter_mut().zip(e.allowed).filter(|(_, ok)| *ok) {
            *sh = n_slots;
            n_slots += 1;
        }
    }
    let mut trig_off = vec![0u32; 2 * n_d + 1];
    let mut trigs = Vec::new();
    for hv in 0..2 {
        for jv in 0..n_d {
            for (a, e) in edges.iter().enumerate() {
                let (d_off, d_items) = &d_inv[a];
                for &jp in &d_items[d_off[jv] as usize..d_off[jv + 1] as usize] {
                    for hp in (0..2).filter(|&hp| e.allowed[hp] && e.heading_after[hp] == hv) {
                        trigs.push(Trigger {
                            base: ((hp * n_d + jp as usize) * n_p) as u32,
                            counter_base: if combine == Combine::Max {
                                (slot[a][hp] as usize * n_pd + jp as usize * n_p) as u32
                            } else {
                                0
                            },
                            p_off_base: p_off_base[a],
                            action: a as u8,
                            class: class[a],
                        });
                    }
                }
            }
            trig_off[hv * n_d + jv + 1] = trigs.len() as u32;
        }
    }
    (trig_off, trigs, n_slots)
}

impl Pass {
    fn new(n_p: usize, n_d: usize, edges: &[Edges], combine: Combine) -> Self {
        let n_pd = n_p * n_d;
        let t = tables(n_p, n_d, edges);
        let (trig_off, trigs, n_slots) = triggers(n_p, n_d, edges, combine, &t);
        let settled = if combine == Combine::Max {
            vec![0u16; n_slots as usize * n_pd]
        } else {
            Vec::new()
        };
        Pass {
            n_p,
            n_pd,
            value: vec![f64::INFINITY; 2 * n_pd],
            policy: vec![NO_ACTION; 2 * n_pd],
            settled,
            done: vec![0u64; (2 * n_pd).div_ceil(64) + 1],
            lens: t.lens,
            queues: vec![VecDeque::new(); t.durations.len()],
            durations: t.durations,
            relaxed: 0,
            trig_off,
            trigs,
            p_off: t.p_off,
            p_items: t.p_items,
        }
    }
}

/// The label-setting itself (see [`label_setting`]).
pub(super) fn settle(
    n_p: usize,
    n_d: usize,
    edges: &[Edges],
    combine: Combine,
    progress: &mut dyn FnMut(usize, usize),
) -> Settled {
    let mut pass = Pass::new(n_p, n_d, edges, combine);
    let finite = match combine {
        Combine::Max => run::<true>(&mut pass, progress),
        Combine::Min => run::<false>(&mut pass, progress),
    };
    let Pass {
        value,
        mut policy,
        relaxed,
        ..
    } = pass;
    for k in 0..n_p {
        // Destination nodes and unreachable nodes carry no action.
        policy[k] = NO_ACTION;
        policy[n_d * n_p + k] = NO_ACTION;
    }
    Settled {
        value,
        policy,
        finite,
        relaxed,
    }
}

/// Settles every reachable node (`MAX`: the upper pass); returns how many.
fn run<const MAX: bool>(pass: &mut Pass, progress: &mut dyn FnMut(usize, usize)) -> usize {
    let n = 2 * pass.n_pd;
    let mut finite = 0usize;
    for h in 0..2 {
        for i in 0..pass.n_p {
            pass.value[h * pass.n_pd + i] = 0.0;
        }
    }
    for h in 0..2 {
        for i in 0..pass.n_p {
            finite += 1;
            pass.relax::<MAX>(h * pass.n_pd + i, 0.0);
        }
    }
    let report_every = (n / 100).max(1);
    let mut next_report = (finite / report_every + 1) * report_every;
    loop {
        let mut best: Option<(usize, f64)> = None;
        for (c, q) in pass.queues.iter().enumerate() {
            if let Some(&(_, t)) = q.front()
                && best.is_none_or(|(_, bt)| t < bt)
            {
                best = Some((c, t));
            }
        }
        let Some((c, _)) = best else { break };
        let Some((u, t)) = pass.queues[c].pop_front() else {
            break;
        };
        let u = u as usize;
        // Each strict improvement pushes once, so the entry is current iff its label is the
        // node's value; stale entries carry a larger label.
        if t > pass.value[u] {
            continue;
        }
        finite += 1;
        if finite == next_report {
            next_report += report_every;
            progress(finite, n);
        }
        pass.relax::<MAX>(u, t);
    }
    progress(n, n);
    finite
}

/// From the internal p-fastest layout to `(h · n_p + i) · n_d + j`.
#[inline(never)]
pub(super) fn to_public<T: Copy + Default>(x: &[T], n_p: usize, n_d: usize) -> Vec<T> {
    let mut out = vec![T::default(); x.len()];
    for h in 0..2 {
        // Blocks of 64 p nodes keep both the reads and the writes in cache.
        for i0 in (0..n_p).step_by(64) {
            let i1 = (i0 + 64).min(n_p);
            for j in 0..n_d {
                let src = &x[(h * n_d + j) * n_p..][..n_p];
                for i in i0..i1 {
                    out[(h * n_p + i) * n_d + j] = src[i];
                }
            }
        }
    }
    out
}
