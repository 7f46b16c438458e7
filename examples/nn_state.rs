//! The network's weight norms read back from a run log's `/nn/state` (what the README quotes
//! about the projection): `cargo run --release --example nn_state -- runs/annsmc-literal-seed1.mcap`
//! prints |Wk|, |Wj| and their bounds at t = 0, 0.1, 0.25, 0.5, 1, 2, 5, 10 s and at the end,
//! and the largest |Wk| and when it happened.

fn main() -> anyhow::Result<()> {
    let path = std::env::args().nth(1).ok_or_else(|| anyhow::anyhow!("usage: nn_state RUN.mcap"))?;
    let msgs = armlab::log::read::read_validated(std::path::Path::new(&path))?;
    let rows: Vec<(f64, serde_json::Value)> = {
        let nn: Vec<_> = msgs.iter().filter(|m| m.channel.topic == "/nn/state").collect();
        let t0 = nn.first().map(|m| m.log_time).ok_or_else(|| anyhow::anyhow!("{path}: no /nn/state"))?;
        nn.iter().map(|m| Ok(((m.log_time - t0) as f64 * 1e-9, serde_json::from_slice(&m.data)?))).collect::<anyhow::Result<_>>()?
    };
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    println!("{path}");
    println!("{:>8} {:>10} {:>10} {:>10} {:>10}", "t (s)", "|Wk|", "MB", "|Wj|", "MB2");
    let mut marks = vec![0.0, 0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0];
    marks.push(rows.last().map_or(0.0, |r| r.0));
    for m in marks {
        if let Some((t, v)) = rows.iter().find(|(t, _)| *t >= m - 1e-9) {
            println!("{t:>8.3} {:>10.4} {:>10.4} {:>10.4} {:>10.4}", f(v, "wk_norm"), f(v, "wk_bound"), f(v, "wj_norm"), f(v, "wj_bound"));
        }
    }
    if let Some((t, v)) = rows.iter().max_by(|a, b| f(&a.1, "wk_norm").total_cmp(&f(&b.1, "wk_norm"))) {
        println!("largest |Wk| = {:.4} at t = {t:.3} s", f(v, "wk_norm"));
    }
    Ok(())
}
