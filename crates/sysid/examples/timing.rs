//! Wall-clock timing of MOESP / PO-MOESP on the benchmark problem with faer
//! running sequentially and with rayon (`cargo run --release -p sysid --example timing`).
use statespace::testing::random_system;
use statespace::TimeDomain;
use std::time::Instant;
use sysid::{moesp, mseq_input, po_moesp, Channel, MoespOptions};

fn main() -> Result<(), sysid::Error> {
    let g = random_system(3, 4, 2, 2, TimeDomain::Discrete { ts: 0.002 });
    let u = mseq_input(6000, 12, &[Channel::new(0.19), Channel::new(50.0)])?;
    let t: Vec<f64> = (0..6000).map(|i| i as f64 * 0.002).collect();
    let y = statespace::lsim(&g, &u, &t, None)?.y;
    let opts = MoespOptions::new(20, 0.002).estimate_x0(false);
    for (name, par) in [("seq", faer::Par::Seq), ("rayon", faer::Par::rayon(0))] {
        faer::set_global_parallelism(par);
        for (alg, f) in [("moesp", moesp as fn(_, _, _) -> _), ("po_moesp", po_moesp)] {
            let mut v = Vec::new();
            for _ in 0..15 {
                let t0 = Instant::now();
                f(&u, &y, &opts)?;
                v.push(t0.elapsed().as_secs_f64() * 1e3);
            }
            v.sort_by(|a, b| a.total_cmp(b));
            println!(
                "{name:5} {alg:8}: median {:.2} ms, min {:.2} ms",
                v[v.len() / 2],
                v[0]
            );
        }
    }
    Ok(())
}
