//! Plugging your own controller into the testbed: implement `Controller<N>` and hand it to
//! `Setup::run`. Here a computed-torque PD law on the controller's nominal model (the paper's
//! closed form on its arm, the URDF's rigid bodies on any other), on the true (rapier,
//! friction, disturbance) arm, compared with the shipped SMC. The law is written once for any
//! joint count `N`; `with_dof!` picks the arm's.
//!
//! `cargo run --release --example custom_controller [URDF]` (default: the paper's arm)

use armlab::controller::{ControlOutput, Controller, Measurement, Nominal};
use armlab::reference::RefPoint;
use armlab::run::{load_arm, run, LogOptions, Setup};
use armlab::scenario::Scenario;
use nalgebra::SVector;

/// tau = M_n (q_d'' - kd e' - kp e) + Vm_n q' + G_n: feedback linearisation on the nominal model.
struct ComputedTorque<const N: usize> {
    nominal: Nominal<N>,
    kp: f64,
    kd: f64,
}

impl<const N: usize> Controller<N> for ComputedTorque<N> {
    fn name(&self) -> &str {
        "computed-torque"
    }

    fn control(&mut self, m: &Measurement<N>, r: &RefPoint<N>) -> ControlOutput<N> {
        let (e, de) = (m.q - r.q, m.qd - r.qd);
        let v = r.qdd - de * self.kd - e * self.kp;
        let tau = self.nominal.mass_matrix(&m.q) * v + self.nominal.bias(&m.q, &m.qd);
        ControlOutput { tau, e, de, s: de + e * 5.0, tau_nominal: tau, tau_switching: SVector::zeros(), zeta_hat: SVector::zeros() }
    }
}

fn compare_on<const N: usize>(s: &Scenario) -> armlab::Result<()> {
    let setup = Setup::<N>::from_scenario(s)?;
    let mut ct = ComputedTorque { nominal: setup.nominal.clone(), kp: 100.0, kd: 20.0 };
    let mine = setup.run(&mut ct, &LogOptions { mcap: Some("runs/computed-torque.mcap".into()), force: true, ..Default::default() })?;
    let smc = run(s, &LogOptions::default())?;
    println!("{} ({N} joints)", setup.arm.source);
    for r in [&mine.report, &smc] {
        let list = |v: &[f64], p: usize| v.iter().map(|x| format!("{x:.p$e}")).collect::<Vec<_>>().join(" / ");
        println!("{:>16}: {}; ISE {}, RMS e late {} rad", r.controller, r.status, list(&r.metrics.ise, 3), list(&r.metrics.rms_late, 2));
    }
    println!("log: runs/computed-torque.mcap");
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let mut s = Scenario::default();
    if let Some(urdf) = std::env::args().nth(1) {
        s.urdf = urdf.into();
    }
    std::fs::create_dir_all("runs")?;
    let n = load_arm(&s)?.dof();
    armlab::with_dof!(n, N => compare_on::<N>(&s))?;
    Ok(())
}
