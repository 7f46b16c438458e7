//! Any bytes through the URDF loader every run uses (the chain): a value or a named error,
//! never a panic; an accepted description builds the engine as the paper's preset does (or is
//! refused by it with a named error) and steps to a finite state.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(chain) = armlab::chain::Chain::from_urdf_str(text, "fuzz.urdf", None, &[]) {
        let config = armlab::plant::engine::EngineConfig::default();
        let Ok(mut p) = armlab::plant::ChainRapierPlant::with_config(text, &chain, 1e-3, &config) else { return };
        let n = chain.dof();
        let tau: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
        p.step(&tau);
        let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
        p.state(&mut q, &mut qd);
        assert!(q.iter().chain(&qd).all(|x| x.is_finite()), "engine state not finite: q {q:?} qd {qd:?}");
    }
});
