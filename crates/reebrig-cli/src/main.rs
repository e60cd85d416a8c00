//! The `reebrig` command: a thin layer over the `reebrig` library.
//!
//! Exit codes: 0 success; 1 internal error (a bug: please report it);
//! 2 bad command line; 3 bad input (a file that cannot be read or used);
//! 4 output could not be written.
//!
//! Every subcommand takes `-q/--quiet`: nothing on standard output but what
//! `--json` asks for (batch: its one summary line), no progress bar.

use clap::{Parser, Subcommand};
use std::process::ExitCode;
use std::time::Instant;

mod cmd;

/// Rig 3-D characters automatically: a skeleton inside the shape from the
/// Reeb graph of a harmonic function, skin weights, glTF/BVH/JSON export.
///
/// Exit codes: 0 success, 1 internal error (a bug), 2 bad command line,
/// 3 bad input file, 4 output not written.
#[derive(Parser)]
#[command(name = "reebrig", version, about, long_about)]
struct Cli {
    /// Print nothing but errors (and the JSON asked for with --json).
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Rig a mesh: skeleton, skin weights, a skinned GLB (the main job).
    Rig(cmd::rig::Args),
    /// Rig every mesh of a folder, in parallel, with a report.
    Batch(cmd::batch::Args),
    /// Counts and topology of a mesh, as read and after conditioning.
    Info(cmd::info::Args),
    /// The skeleton of a mesh: JSON, and a picture in three views.
    Skeleton(cmd::skeleton::Args),
    /// A scalar field on the mesh (harmonic, distance, height), its feature
    /// points and critical points.
    Field(cmd::field::Args),
    /// The Reeb graph of a field on a mesh (JSON, SVG picture).
    Graph(cmd::graph::Args),
    /// Compare a rig with a reference rig (RigNet's measures), or rig and
    /// compare every character of a folder.
    Eval(cmd::eval::Args),
    /// Skin weights for a skeleton you already have (a skinned GLB).
    Skin(cmd::skin::Args),
    /// Deform a skinned GLB by joint rotations and write the posed mesh (OBJ).
    Pose(cmd::pose::Args),
    /// The studio: a local web page to rig, steer and pose a mesh live,
    /// and its JSON API (docs/http-api.md).
    Serve(cmd::serve::Args),
    /// Write a procedural demo rig (GLB, BVH, JSON, PLY) for development.
    #[command(hide = true)]
    DemoRig(cmd::demo_rig::Args),
}

/// What every subcommand is given besides its own arguments.
pub struct Ctx {
    /// `-q/--quiet`: print nothing but errors and the JSON asked for.
    pub quiet: bool,
    /// When the command started (the first thing `main` does): summaries
    /// report the wall time since.
    pub start: Instant,
}

/// An error with the exit code it maps to.
#[derive(Debug)]
pub struct Failure {
    /// Exit code (see the crate doc).
    pub code: u8,
    /// What went wrong, with context.
    pub error: anyhow::Error,
}

impl Failure {
    /// Bad input: exit code 3.
    pub fn input(error: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: 3,
            error: error.into(),
        }
    }
    /// Output not written: exit code 4.
    pub fn output(error: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: 4,
            error: error.into(),
        }
    }
    /// Internal error: exit code 1.
    pub fn internal(error: impl Into<anyhow::Error>) -> Self {
        Failure {
            code: 1,
            error: error.into(),
        }
    }
}

fn main() -> ExitCode {
    let start = Instant::now();
    // A bad command line exits here with code 2, naming what is expected.
    let cli = Cli::parse();
    let ctx = Ctx {
        quiet: cli.quiet,
        start,
    };
    let result = match cli.command {
        Command::Rig(args) => cmd::rig::run(args, &ctx),
        Command::Batch(args) => cmd::batch::run(args, &ctx),
        Command::Info(args) => cmd::info::run(args, &ctx),
        Command::Skeleton(args) => cmd::skeleton::run(args, &ctx),
        Command::Field(args) => cmd::field::run(args, &ctx),
        Command::Graph(args) => cmd::graph::run(args, &ctx),
        Command::Pose(args) => cmd::pose::run(args, &ctx),
        Command::Skin(args) => cmd::skin::run(args, &ctx),
        Command::Eval(args) => cmd::eval::run(args, &ctx),
        Command::Serve(args) => cmd::serve::run(args, &ctx),
        Command::DemoRig(args) => cmd::demo_rig::run(args, &ctx),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", message(&f.error));
            ExitCode::from(f.code)
        }
    }
}

/// The error and its causes joined by `: `, leaving out a cause whose text
/// the message before it already holds (the library's errors name their
/// cause in their own text: "conditioning: vertex 1 ...").
fn message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.is_empty() {
            out = text;
        } else if !out.contains(&text) {
            out = format!("{out}: {text}");
        }
    }
    out
}
