//! Plugging your own controller into the testbed: implement `Controller` and hand it to
//! `run_with`. Here a computed-torque PD law on the paper's nominal model, on the true
//! (rapier, friction, disturbance) arm, compared with the shipped SMC.
//!
//! `cargo run --release --example custom_controller`

use armlab::controller::{ControlOutput, Controller, Measurement};
use armlab::model::ArmParams;
use armlab::reference::RefPoint;
use armlab::run::{run, run_with, LogOptions};
use armlab::scenario::Scenario;
use nalgebra::Vector2;

/// tau = M_n (q_d'' - kd e' - kp e) + Vm_n q' + G_n: feedback linearisation on the nominal model.
struct ComputedTorque {
    nominal: ArmParams,
    kp: f64,
    kd: f64,
}

impl Controller for ComputedTorque {
    fn name(&self) -> &str {
        "computed-torque"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint) -> ControlOutput {
        let (e, de) = (m.q - r.q, m.qd - r.qd);
        let v = r.qdd - de * self.kd - e * self.kp;
        let tau = self.nominal.inverse_dynamics(&m.q, &m.qd, &v);
        ControlOutput { tau, e, de, s: de + e * 5.0, tau_nominal: tau, tau_switching: Vector2::zeros(), zeta_hat: Vector2::zeros() }
    }
}

fn main() -> anyhow::Result<()> {
    let s = Scenario::default();
    std::fs::create_dir_all("runs")?;
    let mut ct = ComputedTorque { nominal: s.nominal, kp: 100.0, kd: 20.0 };
    let mine = run_with(&s, &mut ct, &LogOptions { mcap: Some("runs/computed-torque.mcap".into()), force: true, ..Default::default() })?;
    let smc = run(&s, &LogOptions::default())?;
    for r in [&mine.report, &smc.report] {
        println!("{:>16}: ISE {:.4} / {:.4}, RMS e late {:.2e} / {:.2e} rad", r.controller, r.metrics.ise[0], r.metrics.ise[1], r.metrics.rms_late[0], r.metrics.rms_late[1]);
    }
    println!("log: runs/computed-torque.mcap");
    Ok(())
}
