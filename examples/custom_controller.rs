//! Plugging your own controller into the testbed: implement `Controller` and hand it to
//! the executor (`armlab::execute::execute` with `Driver::Custom`, which records the run as `custom`). Here a computed-torque PD law on the controller's nominal model (the paper's
//! closed form on its arm, the URDF's rigid bodies on any other), on the true (rapier,
//! friction, disturbance) arm, compared with the shipped SMC. The law is written once for any
//! joint count; its vectors are sized once, for the arm.
//!
//! `cargo run --release --example custom_controller [URDF]` (default: the paper's arm)

use armlab::controller::{ControlOutput, Controller, Measurement, Nominal};
use armlab::reference::RefPoint;
use armlab::run::{LogOptions, Setup};
use armlab::execute::run;
use armlab::scenario::Scenario;
use nalgebra::DVector;

/// tau = M_n (q_d'' - kd e' - kp e) + Vm_n q' + G_n: feedback linearisation on the nominal model.
struct ComputedTorque {
    nominal: Nominal,
    kp: f64,
    kd: f64,
    /// The outer loop's acceleration, sized once for the arm (the loop allocates nothing).
    v: DVector<f64>,
}

impl Controller for ComputedTorque {
    fn name(&self) -> &str {
        "computed-torque"
    }

    fn control(&mut self, m: &Measurement, r: &RefPoint, out: &mut ControlOutput) {
        for i in 0..m.q.len() {
            out.e_measured[i] = m.q[i] - r.q[i];
            out.de[i] = m.qd[i] - r.qd[i];
            out.s[i] = out.de[i] + out.e_measured[i] * 5.0;
            self.v[i] = r.qdd[i] - out.de[i] * self.kd - out.e_measured[i] * self.kp;
        }
        out.tau.gemv(1.0, self.nominal.mass_matrix(&m.q), &self.v, 0.0);
        out.tau += self.nominal.bias(&m.q, &m.qd);
        out.tau_nominal.copy_from(&out.tau);
    }
}

fn compare_on(s: &Scenario) -> armlab::Result<()> {
    let setup = Setup::from_scenario(s)?;
    let n = setup.dof();
    let mut ct = ComputedTorque { nominal: setup.nominal.clone(), kp: 100.0, kd: 20.0, v: DVector::zeros(n) };
    let mine = armlab::execute::execute(&setup, armlab::execute::Driver::Custom(&mut ct), &LogOptions { mcap: Some("runs/computed-torque.mcap".into()), force: true, ..Default::default() })?;
    let smc = run(s, &LogOptions::default())?;
    println!("{} ({n} joints)", setup.arm.source);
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
    compare_on(&s)?;
    Ok(())
}
