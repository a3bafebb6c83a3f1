//! scratch
use tomslam::plan::{PlanState, PriorMap};
use tomslam::scenario::Scenario;

fn main() {
    let s = Scenario::paper();
    let start = PlanState::start(&s).unwrap();
    let rot = s.action_index("rotate").unwrap();
    for f in ["fwd5"] {
        let f = s.action_index(f).unwrap();
        for b in ["back5", "back15"] {
            let b = s.action_index(b).unwrap();
            for k in [2usize, 4, 8, 16, 40] {
                for u in [0.0130, 0.0140, 0.0145, 0.0150] {
                    let mut st = start.clone();
                    let mut maxp: f64 = 0.0;
                    let mut turns = 0;
                    let mut ok = true;
                    while st.d_m > 1e-9 {
                        let nx = st.after(&s, f, PriorMap::Scenario).unwrap();
                        if nx.p(&s) <= u {
                            st = nx;
                            maxp = maxp.max(st.p(&s));
                            continue;
                        }
                        turns += 1;
                        if turns > 40 {
                            ok = false;
                            break;
                        }
                        st = st.after(&s, rot, PriorMap::Scenario).unwrap();
                        maxp = maxp.max(st.p(&s));
                        for _ in 0..k {
                            if st.d_m + s.actions[b].delta_d_m() > s.d0_m() + 1e-9 {
                                break;
                            }
                            st = st.after(&s, b, PriorMap::Scenario).unwrap();
                            maxp = maxp.max(st.p(&s));
                        }
                        st = st.after(&s, rot, PriorMap::Scenario).unwrap();
                        maxp = maxp.max(st.p(&s));
                    }
                    println!(
                        "back {} x{k} upper {u}: {} turns {turns} time {:.0} max p {:.5} at d {:.2}",
                        s.actions[b].name,
                        if ok { "reached" } else { "gave up" },
                        st.time_s(&s),
                        maxp,
                        st.d_m
                    );
                }
            }
        }
    }
}
