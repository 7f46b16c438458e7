//! The `armlab` command line: parse, call the library, print (`cli/`); the exit status.

use clap::{CommandFactory, FromArgMatches};
use std::process::ExitCode;

#[macro_use]
mod cli;
use cli::args::{Cli, Command, CompareArgs};
use cli::commands::*;
use std::path::PathBuf;

fn main() -> ExitCode {
    let matches = Cli::command().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    // A flag the command would not use is refused by name before anything runs.
    if let (Some(command), Some((name, sub))) = (&cli.command, matches.subcommand())
        && let Err(e) = cli::refuse::check(command, name, sub)
    {
        eprintln!("armlab: error: {e:#}");
        return ExitCode::from(2);
    }
    armlab::interrupt::install_handler();
    let result = match &cli.command {
        Some(Command::Run(a)) => cmd_run(a),
        Some(Command::Bench(a)) => cmd_bench(a),
        Some(Command::Parity(a)) => cmd_parity(a),
        Some(Command::Layout(a)) => cmd_layout(a),
        Some(Command::Train(a)) => cmd_train(a),
        Some(Command::Compare(a)) => cmd_compare(a),
        Some(Command::Plot(a)) => cmd_plot(a),
        Some(Command::Sweep(a)) => cmd_sweep(a),
        Some(Command::Merge(a)) => cmd_merge(a),
        Some(Command::Rerun(a)) => cmd_rerun(a),
        Some(Command::Inspect(a)) => armlab::inspect::run(a).map(|out| print!("{out}")).map(|()| true).map_err(Into::into),
        // The main job: the paper's comparison with embedded defaults, into runs/.
        None => cmd_compare(&CompareArgs { seeds: 3, train_seeds: 1, out: PathBuf::from("runs"), force: true, ..Default::default() }),
    };
    let interrupted = armlab::interrupt::requested();
    if let (Some(f), Ok(_)) = (cli::out::failure(), &result) {
        // The work is done and its files written, but what it printed was lost.
        let _ = std::io::Write::write_fmt(&mut std::io::stderr(), format_args!("armlab: error: {f}\n"));
        return ExitCode::from(2);
    }
    match result {
        Ok(true) if !interrupted => ExitCode::SUCCESS,
        Ok(_) if interrupted => {
            eprintln!("armlab: interrupted; the logs were finalized and the results written are marked partial");
            ExitCode::from(130)
        }
        Ok(_) => {
            eprintln!("armlab: a run did not complete (see its status above); its log and results were kept");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("armlab: error: {e:#}");
            ExitCode::from(if interrupted { 130 } else { 2 })
        }
    }
}
