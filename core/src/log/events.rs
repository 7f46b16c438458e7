//! Events for the `/log` channel as changes of state, not per-step flags: a condition watched
//! every step (torque saturation of a joint, the projection of eq. 19 acting on Wk or Wj) is
//! reported once when it begins and once when it ends, and anything that toggles faster than a
//! person can read (`hold`, 0.5 s by default) stays one episode.
//!
//! An episode begins on the first step the condition holds and ends once it has not held for
//! `hold` seconds; the end is dated at the last step it held. So a 20 s run gives at most
//! `20 / hold + 1` episodes per condition, however the condition chatters.

/// How long a condition must stay off before its episode is reported as ended (s).
pub const DEFAULT_HOLD_S: f64 = 0.5;

/// A change of an [`Episodes`] tracker's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Change {
    /// The condition began to hold at this step.
    Began,
    /// The episode that began at `since` ended: the condition last held at `until`, and held
    /// on `duty` (0..=1) of the steps from `since` to `until`.
    Ended { since: f64, until: f64, duty: f64 },
}

#[derive(Debug, Clone, Copy)]
enum State {
    Idle,
    Active {
        since: f64,
        last_on: f64,
        on_steps: usize,
        /// Steps from `since` to `last_on`, both included.
        steps_to_last_on: usize,
        steps: usize,
    },
}

/// Debounced episodes of one boolean condition, fed once per step.
#[derive(Debug, Clone, Copy)]
pub struct Episodes {
    hold: f64,
    state: State,
}

impl Episodes {
    /// A tracker that ends an episode after `hold` seconds without the condition.
    pub fn new(hold: f64) -> Self {
        Episodes { hold, state: State::Idle }
    }

    /// Whether an episode is open.
    pub fn active(&self) -> bool {
        matches!(self.state, State::Active { .. })
    }

    /// Feeds the condition at step time `t` (s); returns the change it makes, if any.
    pub fn update(&mut self, t: f64, on: bool) -> Option<Change> {
        match (&mut self.state, on) {
            (State::Idle, false) => None,
            (State::Idle, true) => {
                self.state = State::Active { since: t, last_on: t, on_steps: 1, steps_to_last_on: 1, steps: 1 };
                Some(Change::Began)
            }
            (State::Active { last_on, on_steps, steps_to_last_on, steps, .. }, true) => {
                *steps += 1;
                *on_steps += 1;
                *steps_to_last_on = *steps;
                *last_on = t;
                None
            }
            (State::Active { since, last_on, on_steps, steps_to_last_on, steps }, false) => {
                *steps += 1;
                if t - *last_on >= self.hold {
                    let change = Change::Ended { since: *since, until: *last_on, duty: *on_steps as f64 / *steps_to_last_on as f64 };
                    self.state = State::Idle;
                    Some(change)
                } else {
                    None
                }
            }
        }
    }

    /// Closes an open episode at the end of the run.
    pub fn close(&mut self) -> Option<Change> {
        match self.state {
            State::Idle => None,
            State::Active { since, last_on, on_steps, steps_to_last_on, .. } => {
                self.state = State::Idle;
                Some(Change::Ended { since, until: last_on, duty: on_steps as f64 / steps_to_last_on as f64 })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds `on(k)` at 1 kHz for `steps` steps, then closes; returns every change with its time.
    fn feed(steps: usize, on: impl Fn(usize) -> bool) -> Vec<(f64, Change)> {
        let mut e = Episodes::new(0.5);
        let mut out = Vec::new();
        for k in 0..steps {
            let t = k as f64 * 1e-3;
            if let Some(c) = e.update(t, on(k)) {
                out.push((t, c));
            }
        }
        out.extend(e.close().map(|c| (steps as f64 * 1e-3, c)));
        out
    }

    #[test]
    fn a_condition_toggling_every_step_is_one_episode() {
        // On at even steps for 10 s: 10 000 toggles, one episode (began at 0, closed at the end).
        let c = feed(10_000, |k| k % 2 == 0);
        assert_eq!(c.len(), 2, "{c:?}");
        assert_eq!(c[0], (0.0, Change::Began));
        match c[1].1 {
            Change::Ended { since, until, duty } => {
                assert_eq!(since, 0.0);
                assert!((until - 9.998).abs() < 1e-12, "{until}");
                // 5000 on-steps among the 9999 steps from 0 to 9.998 s.
                assert!((duty - 5000.0 / 9999.0).abs() < 1e-12, "{duty}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn episodes_separated_by_more_than_the_hold_are_reported_apart() {
        // On for 0.1 s, off for 1 s, on for 0.1 s, off to the end (3 s in all).
        let on = |k: usize| k < 100 || (1100..1200).contains(&k);
        let c = feed(3000, on);
        let kinds: Vec<_> = c.iter().map(|(t, c)| (*t, matches!(c, Change::Began))).collect();
        // Began at 0; ended once 0.5 s passed after 0.099 (at 0.599); began at 1.1; ended at 1.699.
        let want = [(0.0, true), (0.599, false), (1.1, true), (1.699, false)];
        assert_eq!(kinds.len(), want.len(), "{c:?}");
        for ((t, b), (wt, wb)) in kinds.iter().zip(want) {
            // Within one step: whether 0.5 s has passed is decided on the step grid.
            assert!((t - wt).abs() < 1.5e-3 && *b == wb, "{c:?}");
        }
        match c[1].1 {
            Change::Ended { since, until, duty } => {
                assert!(since == 0.0 && (until - 0.099).abs() < 1e-12 && duty == 1.0, "{c:?}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn gaps_shorter_than_the_hold_do_not_end_an_episode() {
        // On 0.2 s, off 0.4 s, repeated for 6 s: gaps < 0.5 s, one episode.
        let c = feed(6000, |k| k % 600 < 200);
        assert_eq!(c.len(), 2, "{c:?}");
    }
}
