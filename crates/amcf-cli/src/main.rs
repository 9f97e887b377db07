//! `amcf`: track image sequences, evaluate benchmarks the way the papers do, score result
//! folders, run a self-contained demo, and serve the web application.

mod commands;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// AMCF visual tracker: track, evaluate and score (Li et al., IROS 2020).
#[derive(Parser, Debug)]
#[command(name = "amcf", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Track one sequence folder (img/ + optional groundtruth_rect.txt) and print one
    /// `x,y,w,h` line per frame (1-based OTB convention).
    Track(commands::TrackArgs),
    /// Track every sequence of a dataset, score it, write results, a table, JSON and plots.
    Eval(commands::EvalArgs),
    /// Score result folders against annotations without tracking.
    Score(commands::ScoreArgs),
    /// Generate a synthetic sequence, track it and write an annotated GIF and plots to ./amcf-demo/.
    Demo(commands::DemoArgs),
    /// Serve the web application on 127.0.0.1: open a sequence or a video in a browser, draw
    /// the box, watch it tracked, correct it, export.
    Serve(commands::ServeArgs),
}

fn main() -> ExitCode {
    // A bug must still end with one line, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("error: internal error: {info}");
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            // One line, as every other error: clap's message without its usage block.
            let text = e.to_string();
            let message: Vec<&str> = text
                .lines()
                .map(str::trim)
                .filter(|l| {
                    !l.is_empty()
                        && !l.starts_with("Usage:")
                        && !l.starts_with("For more information")
                })
                .collect();
            eprintln!("{} (see `amcf --help`)", message.join(" "));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Track(a) => commands::track(a),
        Command::Eval(a) => commands::eval(a),
        Command::Score(a) => commands::score(a),
        Command::Demo(a) => commands::demo(a),
        Command::Serve(a) => commands::serve(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
