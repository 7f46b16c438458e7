//! The run's header: what a run chose, printed before it runs (`armlab run`, `armlab compare`)
//! and taken from the resolved scenario that the report records, so that what is printed is
//! what `armlab rerun` runs. It lists the arm's chain (root, tip, joints by name, the welded
//! joints and why: [`chain_lines`]), then the preset's values: nominal model, reference,
//! initial state, disturbance and engine ([`crate::preset::describe`]). Presentation only: no
//! paper equation, nothing here changes a run.

use crate::chain::Chain;
use crate::run::Setup;
use crate::scenario::Scenario;

/// The chain's lines of the header: the root and the tip (and how the tip was chosen), the
/// joints by name, and every welded (locked) joint with its value and why. `asked` is the
/// scenario as given, before resolution, which says which choices were the user's.
pub fn chain_lines(chain: &Chain, asked: &Scenario) -> Vec<String> {
    let tip_why = match (&asked.tip, &chain.tip_choice) {
        (Some(_), _) => "as given".to_string(),
        (None, Some(notice)) if notice.starts_with("default") => notice.clone(),
        (None, Some(notice)) => format!("default: {notice}"),
        (None, None) => "default: the leaf reached through the most actuated joints".to_string(),
    };
    let joints: Vec<String> = chain.joints.iter().enumerate().map(|(i, j)| format!("{} {} ({})", i + 1, j.name, j.kind.as_str())).collect();
    let locks = if chain.locked.is_empty() {
        "none".to_string()
    } else {
        chain
            .locked
            .iter()
            .map(|l| format!("{} = {} ({})", l.joint, l.value, l.reason))
            .collect::<Vec<_>>()
            .join("; ")
    };
    vec![
        format!("chain: root '{}'{}, tip '{}' ({tip_why})", chain.chain_root, if asked.root.is_some() { " (as given)" } else { "" }, chain.tip),
        format!("  joints: {}", joints.join(", ")),
        format!("  locked joints: {locks}"),
    ]
}

/// The whole header of a run of `setup` (resolved from `asked`), one line per item, unindented.
pub fn header(setup: &Setup, asked: &Scenario) -> String {
    let mut lines = chain_lines(&setup.arm.chain, asked);
    lines.extend(setup.preset_summary().lines().map(str::to_string));
    lines.extend(setup.nominal_notice.iter().map(|n| format!("  note: {n}")));
    lines.join("\n")
}

/// The header's last line: the identity of the experiment about to run (`setup`'s resolved
/// scenario, [`crate::identity::of`]), printed once every file it reads is known (a run that
/// trains its network first prints it after the training, when its weights file exists).
pub fn identity_line(setup: &Setup) -> String {
    match crate::identity::of(&setup.scenario()) {
        Ok(id) => format!("experiment identity: {} (the build, the files' bytes and every resolved value)", id.short(16)),
        Err(e) => format!("experiment identity: not available ({e})"),
    }
}
