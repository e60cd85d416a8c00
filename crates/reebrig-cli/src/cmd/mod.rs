//! One module per subcommand: each has `Args` (clap) and `run`.

pub mod batch;
pub mod demo;
pub mod demo_rig;
pub mod eval;
pub mod field;
pub mod graph;
pub mod info;
pub mod pipeline;
pub mod pose;
pub mod rig;
pub mod serve;
pub mod skeleton;
pub mod skin;

use crate::{Ctx, Failure};

/// Writes a report to standard output (exit code 4 when it cannot be
/// written); with `--quiet`, only a JSON report asked for with `--json`.
pub fn print_report(out: &str, json: bool, ctx: &Ctx) -> Result<(), Failure> {
    if ctx.quiet && !json {
        return Ok(());
    }
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(out.as_bytes())
        .and_then(|()| stdout.flush())
        .map_err(Failure::output)
}

/// Writes `text` to `path` atomically (temporary file, then rename), or to
/// standard output alone when `path` is `-`.
pub fn emit_json(path: &std::path::Path, text: &str) -> Result<(), Failure> {
    use std::io::Write;
    if path == std::path::Path::new("-") {
        let mut out = std::io::stdout().lock();
        return out
            .write_all(text.as_bytes())
            .and_then(|()| out.flush())
            .map_err(|e| Failure::output(anyhow::anyhow!("stdout: {e}")));
    }
    reebrig::io::atomic_write(path, |w| w.write_all(text.as_bytes())).map_err(Failure::output)
}
