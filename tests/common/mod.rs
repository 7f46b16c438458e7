//! Shared helpers for the integration tests: arms from the shipped URDFs and from text, the
//! engine as the paper's preset builds it, and the paper's closed form integrated by RK4 (an
//! independent twin of the chain's recursive algorithms and of rapier).
#![allow(dead_code)]

use armlab::arm::Arm;
use armlab::chain::Chain;
use armlab::model::{ArmParams, GRAVITY};
use armlab::plant::engine::EngineConfig;
use armlab::plant::{ChainRapierPlant, JointState, Plant};
use nalgebra::{DVector, Vector2};
use std::path::PathBuf;

// The scratch-folder guard, for `arm_from_text` (a test crate that makes folders of its own
// includes the same file itself).
#[path = "../support/scratch.rs"]
pub mod scratch;

/// Path of a shipped URDF.
pub fn urdf_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("urdf").join(name)
}

/// A shipped arm, read as every run reads it (its chain, default tip, and the family check).
pub fn arm(name: &str) -> Arm {
    Arm::load(&urdf_path(name), None, &[]).expect("shipped URDF loads")
}

/// An arm from URDF text: written to a file of its own (named `label`) and loaded as a run
/// loads it. Returns the arm, the file, and the guard of the file's scratch folder (hold it
/// while the file is used: the folder is removed when it drops).
pub fn arm_from_text(text: &str, label: &str) -> (Arm, PathBuf, scratch::Scratch) {
    let dir = scratch::Scratch::new(&format!("text-{label}"));
    let path = dir.join(label);
    std::fs::write(&path, text).unwrap();
    (Arm::load(&path, None, &[]).unwrap_or_else(|e| panic!("{label}: {e}")), path, dir)
}

/// The chain of URDF text (default tip, no locks); panics naming `label` if refused.
pub fn chain_of(text: &str, label: &str) -> Chain {
    Chain::from_urdf_str(text, label, None, &[]).unwrap_or_else(|e| panic!("{label}: {e}"))
}

/// The engine of a chain as the paper's preset builds it ([`EngineConfig::default`]).
pub fn engine(text: &str, chain: &Chain, dt: f64) -> ChainRapierPlant {
    ChainRapierPlant::with_config(text, chain, dt, &EngineConfig::default()).expect("the engine builds")
}

/// The engine of a two-joint chain behind the [`Plant`] trait, as a run drives it.
pub struct Engine2(pub ChainRapierPlant, pub f64);

impl Engine2 {
    pub fn new(text: &str, chain: &Chain, dt: f64) -> Self {
        assert_eq!(chain.dof(), 2);
        Engine2(engine(text, chain, dt), dt)
    }
}

impl Plant for Engine2 {
    fn dof(&self) -> usize {
        2
    }
    fn dt(&self) -> f64 {
        self.1
    }
    fn state_into(&self, s: &mut JointState) {
        self.0.state(s.q.as_mut_slice(), s.qd.as_mut_slice());
    }
    fn set_state(&mut self, s: &JointState) {
        self.0.set_state(s.q.as_slice(), s.qd.as_slice())
    }
    fn step(&mut self, tau: &DVector<f64>) {
        self.0.step(tau.as_slice())
    }
    fn name(&self) -> &'static str {
        "rapier"
    }
}

/// The closed form's parameters (core/src/model.rs) of an arm of the paper's family, read off its
/// chain: link masses, centres of mass along x, inertias about y (the joint axis), joint 2's
/// distance along link 1, and link 2's reach (the family check's). Panics off the family.
pub fn closed_form_params(arm: &Arm) -> ArmParams {
    let family = arm.family.as_ref().unwrap_or_else(|why| panic!("{}: not of the paper's family: {why}", arm.source));
    let [j1, j2] = &arm.chain.joints[..] else { unreachable!("the family has two joints") };
    ArmParams {
        m1: j1.body.mass,
        m2: j2.body.mass,
        l1: j2.origin.pos.x,
        l2: family.tip_reach,
        lc1: j1.body.com.x,
        lc2: j2.body.com.x,
        i1: j1.body.inertia[(1, 1)],
        i2: j2.body.inertia[(1, 1)],
        g: GRAVITY,
    }
}

/// Whether two sets of closed-form parameters agree to 1e-12 (relative): the chain's inertias
/// come out of a weld's parallel-axis sums, a few ulps off the URDF's decimal.
pub fn params_close(a: &ArmParams, b: &ArmParams) -> bool {
    let (x, y) = ([a.m1, a.m2, a.l1, a.l2, a.lc1, a.lc2, a.i1, a.i2, a.g], [b.m1, b.m2, b.l1, b.l2, b.lc1, b.lc2, b.i1, b.i2, b.g]);
    x.iter().zip(&y).all(|(u, v)| (u - v).abs() <= 1e-12 * u.abs().max(v.abs()).max(1.0))
}

/// Velocity scale of [`ClosedForm`]'s regularised dry friction (rad/s), as in the chain's
/// analytic plant before its exact Coulomb friction (`armlab::dynamics::DRY_FRICTION_V0`).
pub const COULOMB_V0: f64 = 1e-3;

/// Classic RK4 of the paper's closed form (eq. 1, `ArmParams` of core/src/model.rs) with viscous
/// damping `F q'` and regularised dry friction `fc tanh(q'/v0)`: the two-link twin that shares
/// no code with the chain's recursive algorithms (CRBA, RNEA) nor with rapier.
#[derive(Debug, Clone)]
pub struct ClosedForm {
    pub params: ArmParams,
    pub damping: Vector2<f64>,
    pub friction: Vector2<f64>,
    pub dt: f64,
    /// Positions and velocities.
    pub q: Vector2<f64>,
    pub qd: Vector2<f64>,
    /// The dry friction's velocity scale: `fc tanh(q'/v0)`, or with 0 the sharp `fc sign(q')`
    /// (0 at rest, no sticking: the chain plant's exact Coulomb friction while no joint stops).
    pub coulomb_v0: f64,
}

impl ClosedForm {
    pub fn new(params: ArmParams, damping: [f64; 2], friction: [f64; 2], dt: f64) -> Self {
        ClosedForm { params, damping: damping.into(), friction: friction.into(), dt, q: Vector2::zeros(), qd: Vector2::zeros(), coulomb_v0: COULOMB_V0 }
    }

    fn accel(&self, q: &Vector2<f64>, qd: &Vector2<f64>, tau: &Vector2<f64>) -> Vector2<f64> {
        let v0 = self.coulomb_v0;
        let fric = self.damping.component_mul(qd) + self.friction.component_mul(&qd.map(|v| if v0 > 0.0 { (v / v0).tanh() } else if v == 0.0 { 0.0 } else { v.signum() }));
        self.params.forward_dynamics(q, qd, &(tau - fric)).unwrap_or_else(|| Vector2::repeat(f64::NAN))
    }
}

impl Plant for ClosedForm {
    fn dof(&self) -> usize {
        2
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn state_into(&self, s: &mut JointState) {
        s.q.copy_from(&self.q);
        s.qd.copy_from(&self.qd);
    }
    fn set_state(&mut self, s: &JointState) {
        self.q = Vector2::new(s.q[0], s.q[1]);
        self.qd = Vector2::new(s.qd[0], s.qd[1]);
    }
    fn step(&mut self, tau: &DVector<f64>) {
        let h = self.dt;
        let tau = &Vector2::new(tau[0], tau[1]);
        let (q, qd) = (self.q, self.qd);
        let k1q = qd;
        let k1v = self.accel(&q, &qd, tau);
        let k2q = qd + k1v * (h / 2.0);
        let k2v = self.accel(&(q + k1q * (h / 2.0)), &k2q, tau);
        let k3q = qd + k2v * (h / 2.0);
        let k3v = self.accel(&(q + k2q * (h / 2.0)), &k3q, tau);
        let k4q = qd + k3v * h;
        let k4v = self.accel(&(q + k3q * h), &k4q, tau);
        self.q = q + (k1q + 2.0 * k2q + 2.0 * k3q + k4q) * (h / 6.0);
        self.qd = qd + (k1v + 2.0 * k2v + 2.0 * k3v + k4v) * (h / 6.0);
    }
    fn name(&self) -> &'static str {
        "closed form"
    }
}

/// The paper's arm URDF text.
pub fn paper_text() -> String {
    std::fs::read_to_string(urdf_path("two_link.urdf")).expect("read two_link.urdf")
}

/// The paper's arm text with `from` replaced by `to` (for variants and bad inputs).
pub fn paper_text_with(from: &str, to: &str) -> String {
    let text = paper_text();
    assert!(text.contains(from), "pattern {from:?} not in two_link.urdf");
    text.replacen(from, to, 1)
}

/// Small deterministic pseudo-random numbers for test inputs (xorshift64*).
pub struct TestRng(pub u64);

impl TestRng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// A Foxglove WebSocket client (subprotocol `foxglove.sdk.v1`) on the loopback live server at
/// `port`, reading with `read_timeout`.
pub fn ws_connect(port: u16, read_timeout: std::time::Duration) -> tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<std::net::TcpStream>> {
    use tungstenite::client::IntoClientRequest;
    let mut req = format!("ws://127.0.0.1:{port}").into_client_request().unwrap();
    req.headers_mut().insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (ws, _) = tungstenite::connect(req).expect("connect to the live server");
    if let tungstenite::stream::MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(read_timeout)).unwrap();
    }
    ws
}

/// How long a test waits for something it needs before it gives up and says what it waited
/// for. Generous (a loaded machine many times slower than a developer's still gets there); it
/// is never the thing a test checks.
pub const WAIT_CAP: std::time::Duration = std::time::Duration::from_secs(180);

/// A child `armlab` process whose stderr is read on a thread of its own, so that a test waits
/// on what the child says (a line on stderr) instead of on the clock.
pub struct Watched {
    pub child: std::process::Child,
    lines: std::sync::mpsc::Receiver<String>,
    reader: Option<std::thread::JoinHandle<()>>,
    /// Everything read from stderr so far.
    pub stderr: String,
}

impl Watched {
    /// Spawns `armlab ARGS` in `dir` with stdin closed and stdout discarded.
    pub fn spawn(dir: &std::path::Path, args: &[&str]) -> Watched {
        use std::process::{Command, Stdio};
        let mut child = Command::new(env!("CARGO_BIN_EXE_armlab"))
            .current_dir(dir)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn armlab");
        let stderr = child.stderr.take().expect("piped stderr");
        let (tx, lines) = std::sync::mpsc::channel();
        let reader = std::thread::spawn(move || {
            for line in std::io::BufRead::lines(std::io::BufReader::new(stderr)) {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Watched { child, lines, reader: Some(reader), stderr: String::new() }
    }

    /// Waits until the child writes a line on stderr that contains `text`, and returns it.
    /// Panics, saying what it waited for and what the child said, if the child exits first or
    /// [`WAIT_CAP`] passes.
    pub fn wait_for_line(&mut self, text: &str) -> String {
        let start = std::time::Instant::now();
        loop {
            let left = WAIT_CAP.saturating_sub(start.elapsed());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    self.stderr.push_str(&line);
                    self.stderr.push('\n');
                    if line.contains(text) {
                        return line;
                    }
                }
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    self.child.kill().ok();
                    panic!("waited {WAIT_CAP:?} (the cap) for a stderr line containing {text:?}; it said:\n{}", self.stderr);
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    let status = self.child.wait().ok();
                    panic!("armlab ended ({status:?}) before a stderr line containing {text:?}; it said:\n{}", self.stderr);
                }
            }
        }
    }

    /// Sends SIGINT.
    pub fn sigint(&self) {
        let st = std::process::Command::new("kill").args(["-INT", &self.child.id().to_string()]).status().expect("run kill");
        assert!(st.success(), "kill -INT {} failed", self.child.id());
    }

    /// Waits for the child to exit (at most [`WAIT_CAP`], else it is killed and the test
    /// fails saying so) and returns its exit code (-1 for a signal) and all of its stderr.
    pub fn wait_exit(mut self) -> (i32, String) {
        let start = std::time::Instant::now();
        let status = loop {
            if let Some(status) = self.child.try_wait().expect("try_wait") {
                break status;
            }
            if start.elapsed() > WAIT_CAP {
                self.child.kill().ok();
                panic!("armlab did not exit within {WAIT_CAP:?} (the cap); it said:\n{}", self.stderr);
            }
            std::thread::sleep(std::time::Duration::from_millis(20));
        };
        // The child has exited: its stderr reaches EOF, and the reader ends once it is read.
        if let Some(r) = self.reader.take() {
            r.join().ok();
        }
        while let Ok(line) = self.lines.try_recv() {
            self.stderr.push_str(&line);
            self.stderr.push('\n');
        }
        (status.code().unwrap_or(-1), std::mem::take(&mut self.stderr))
    }

    /// Sends SIGINT and waits for the exit: [`Watched::sigint`] then [`Watched::wait_exit`].
    pub fn interrupt(self) -> (i32, String) {
        self.sigint();
        self.wait_exit()
    }
}

impl Drop for Watched {
    /// A test that fails before the child exits leaves no process running: it is killed and
    /// reaped.
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            self.child.kill().ok();
            self.child.wait().ok();
        }
    }
}

/// `Command::output`, capped: the child's exit is waited for at most [`WAIT_CAP`]; past it the
/// child is killed and the test fails saying so (a hung child never hangs the suite).
pub trait CappedOutput {
    fn output_capped(&mut self) -> std::process::Output;
}

impl CappedOutput for std::process::Command {
    fn output_capped(&mut self) -> std::process::Output {
        use std::io::Read;
        use std::process::Stdio;
        let mut child = self.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
        let (mut out, mut err) = (child.stdout.take().expect("stdout"), child.stderr.take().expect("stderr"));
        let out = std::thread::spawn(move || {
            let mut b = Vec::new();
            out.read_to_end(&mut b).ok();
            b
        });
        let err = std::thread::spawn(move || {
            let mut b = Vec::new();
            err.read_to_end(&mut b).ok();
            b
        });
        let start = std::time::Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().expect("try_wait") {
                break s;
            }
            if start.elapsed() > WAIT_CAP {
                child.kill().ok();
                child.wait().ok();
                panic!("{self:?} did not exit within {WAIT_CAP:?} (the cap)");
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        };
        std::process::Output { status, stdout: out.join().unwrap_or_default(), stderr: err.join().unwrap_or_default() }
    }
}

/// Polls `cond` until it holds; panics naming `what` if [`WAIT_CAP`] passes first.
pub fn wait_until(what: &str, mut cond: impl FnMut() -> bool) {
    let start = std::time::Instant::now();
    while !cond() {
        if start.elapsed() > WAIT_CAP {
            panic!("waited {WAIT_CAP:?} (the cap) for {what}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// Whether the MCAP file at `path`, possibly still being written, already holds a message on
/// `topic` in a chunk written whole (the stream is read up to the first incomplete record).
pub fn mcap_has_message(path: &std::path::Path, topic: &str) -> bool {
    let Ok(bytes) = std::fs::read(path) else { return false };
    let Ok(stream) = mcap::MessageStream::new(&bytes) else { return false };
    for m in stream {
        match m {
            Ok(m) if m.channel.topic == topic => return true,
            Ok(_) => {}
            Err(_) => return false,
        }
    }
    false
}

/// The 7-joint Panda's reference centred at its joints' range centres: the default before
/// issue 22, where joints 1 and 3 are collinear (joint 2 at 0). Since then the default moves
/// joint 2's centre to 1.0 rad (src/singular.rs); tests whose numbers were measured at the
/// range centres pin them with this.
pub fn panda_range_centres() -> armlab::reference::Reference {
    let centres = vec![0.0, 0.0, 0.0, 0.5 * (-3.0718 - 0.0698), 0.0, 0.5 * (-0.0175 + 3.7525), 0.0];
    armlab::reference::Reference::Sines(armlab::reference::Sines { center: Some(armlab::joints::PerJoint::each(centres)), ..Default::default() })
}

/// An `n`-joint arm (`link0` .. `linkN`, joints `joint1` .. `jointN` about z, y, y, ... z),
/// then `extra` (links and joints hung from `linkN`).
pub fn serial_arm(n: usize, extra: &str) -> String {
    let inertial = r#"<inertial><origin xyz="0.02 0.01 0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.008"/></inertial>"#;
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"serial\">\n  <link name=\"link0\"/>\n");
    for i in 1..=n {
        let axis = if i == 1 || i == n { "0 0 1" } else { "0 1 0" };
        s += &format!(
            "  <link name=\"link{i}\">{inertial}</link>\n  <joint name=\"joint{i}\" type=\"revolute\"><parent link=\"link{}\"/><child link=\"link{i}\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"{axis}\"/><limit lower=\"-3\" upper=\"3\" effort=\"50\" velocity=\"3\"/></joint>\n",
            i - 1
        );
    }
    s + extra + "</robot>\n"
}

/// A two-joint arm in a horizontal plane (gravity loads neither joint) whose light second
/// joint has 1 N m of dry friction, more than SMC ever commands it: friction holds it where it
/// starts (`coulomb_twin.rs`, `first_run_parity.rs`).
pub const HELD_BY_FRICTION: &str = r#"<robot name="held">
  <link name="base_link"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="10"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0.25 0 0"/><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0208" iyz="0" izz="0.0208"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="10"/>
    <dynamics damping="0" friction="1"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0.05 0 0"/><mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
</robot>
"#;
