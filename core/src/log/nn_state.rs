//! The `/nn/state` message (LOGGING.md): a snapshot of a controller's network, taken from its
//! [`NetworkView`] (flat weights, since Foxglove cannot plot arrays of arrays; Frobenius norms;
//! the projection's bounds of eq. 19 and its activity). Presentation only: nothing here changes
//! a run.

use crate::controller::NetworkView;

/// A snapshot of a controller's network for the log.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct NnState {
    /// `Wj` row-major (inputs x hidden, 5 x 5 on two joints).
    pub wj: Vec<f64>,
    /// `Wk` row-major (hidden x outputs, 5 x 2 on two joints).
    pub wk: Vec<f64>,
    pub wj_norm: f64,
    pub wk_norm: f64,
    /// Projection bounds (MB2 on |Wj|, MB on |Wk|); absent for frozen networks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wj_bound: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wk_bound: Option<f64>,
    /// Whether the projection modified this step's update.
    pub wj_projecting: bool,
    pub wk_projecting: bool,
}

impl NnState {
    /// A new snapshot of `view`.
    pub fn of(view: NetworkView<'_>) -> Self {
        let mut s = NnState::default();
        s.fill(view);
        s
    }

    /// The snapshot of `view` into `self`: the weight vectors keep their capacity (no
    /// allocation once they have held the network: the log's per-sample path).
    pub fn fill(&mut self, view: NetworkView<'_>) {
        let rows = |m: &nalgebra::DMatrix<f64>, out: &mut Vec<f64>| {
            out.clear();
            for r in 0..m.nrows() {
                out.extend((0..m.ncols()).map(|c| m[(r, c)]));
            }
        };
        let net = view.net;
        rows(&net.wj, &mut self.wj);
        rows(&net.wk, &mut self.wk);
        self.wj_norm = net.wj.norm();
        self.wk_norm = net.wk.norm();
        self.wj_bound = view.adaptive.map(|a| a.wj_bound);
        self.wk_bound = view.adaptive.map(|a| a.wk_bound);
        self.wj_projecting = view.adaptive.is_some_and(|a| a.projecting.1);
        self.wk_projecting = view.adaptive.is_some_and(|a| a.projecting.0);
    }
}
