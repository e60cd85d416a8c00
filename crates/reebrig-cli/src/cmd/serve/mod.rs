//! `reebrig serve [--port 8080] [--host 127.0.0.1] [--open] [--max-upload
//! 256MB]`: the studio, a local web page to rig, steer and pose a character
//! live, and the JSON API it uses (`docs/http-api.md`).
//!
//! | file | what |
//! |---|---|
//! | `api.rs` | the routes and their handlers, the errors as `{"error": ...}` |
//! | `store.rs` | the meshes kept in memory (a small LRU), each with its [`reebrig::Rigger`] and last rig |
//! | `options.rs` | the JSON options, set through the library's named options (the CLI's names, values and messages) |
//! | `assets.rs` | the page and three.js, embedded in the binary |
//!
//! Nothing from a request reaches the file system: meshes are read from
//! the uploaded bytes, downloads are made in memory, assets are compiled in.

mod api;
mod assets;
mod options;
mod store;
#[cfg(test)]
mod tests;

use crate::{Ctx, Failure};
use std::net::IpAddr;

/// Arguments of `reebrig serve`.
#[derive(clap::Args)]
pub struct Args {
    /// The port to listen on (0: any free port; the address is printed).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// The address to listen on. Default: localhost only (another address
    /// serves the page and its API to the network, without any password).
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// Open the page in the desktop's browser (xdg-open, open or start).
    #[arg(long)]
    pub open: bool,
    /// The largest mesh file accepted: a number of bytes with an optional
    /// unit, KB, MB, GB (powers of 1000) or KiB, MiB, GiB.
    #[arg(long, default_value = "256MB", value_parser = parse_size)]
    pub max_upload: u64,
}

/// A size such as `256MB`, `1.5GiB` or `1000` (bytes).
pub fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let factor: f64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "kb" | "k" => 1e3,
        "mb" | "m" => 1e6,
        "gb" | "g" => 1e9,
        "kib" => 1024.0,
        "mib" => 1024.0 * 1024.0,
        "gib" => 1024.0 * 1024.0 * 1024.0,
        _ => {
            return Err(format!(
                "{s:?}: use bytes, or a number with KB, MB, GB, KiB, MiB or GiB"
            ));
        }
    };
    number
        .parse::<f64>()
        .ok()
        .map(|x| x * factor)
        .filter(|x| x.is_finite() && *x >= 1.0 && *x <= u64::MAX as f64)
        .map(|x| x as u64)
        .ok_or_else(|| format!("{s:?}: use a size of at least 1 byte, such as 256MB"))
}

/// Runs `reebrig serve` until Ctrl+C (or SIGTERM): requests in flight
/// are answered, then the command exits 0.
pub fn run(args: Args, ctx: &Ctx) -> Result<(), Failure> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(Failure::internal)?;
    runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind((args.host, args.port))
            .await
            .map_err(|e| {
                Failure::input(anyhow::anyhow!(
                    "cannot listen on {}:{}: {e} (choose another --port, or 0 for any free one)",
                    args.host,
                    args.port
                ))
            })?;
        let addr = listener.local_addr().map_err(Failure::internal)?;
        let url = format!("http://{addr}/");
        if !ctx.quiet {
            println!("reebrig studio: {url} (Ctrl+C stops it)");
        }
        if args.open {
            open_in_browser(&url);
        }
        let app = api::router(api::Config {
            max_upload: args.max_upload,
        });
        axum::serve(listener, app)
            .with_graceful_shutdown(shutdown())
            .await
            .map_err(Failure::internal)
    })
}

/// Resolves at Ctrl+C or, on Unix, SIGTERM.
async fn shutdown() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        match signal(SignalKind::terminate()) {
            Ok(mut term) => {
                tokio::select! {
                    _ = ctrl_c => {}
                    _ = term.recv() => {}
                }
            }
            Err(_) => ctrl_c.await,
        }
    }
    #[cfg(not(unix))]
    ctrl_c.await;
}

/// Asks the desktop to open `url`; says so on standard error when it
/// cannot (the server runs on regardless).
fn open_in_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(windows) {
        "explorer"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(opener)
        .arg(url)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
    {
        eprintln!("warning: could not open a browser ({opener}: {e}); open {url} yourself");
    }
}
