//! `amcf serve`: the local web application ([`amcf_serve`]).

use std::net::IpAddr;
use std::path::PathBuf;

use clap::Args;

use super::CliResult;

/// Arguments of `amcf serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// The folder whose sequences and videos the page may open (nothing outside it is read).
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Port to listen on (0: any free port).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// Address to listen on. Anything but loopback makes the server, and every file under the
    /// root, reachable from other machines.
    #[arg(long, default_value = "127.0.0.1")]
    host: IpAddr,
    /// Largest upload accepted: bytes, or with a K, M or G suffix (powers of 1024).
    #[arg(long, default_value = "2G", value_parser = parse_size)]
    max_upload: u64,
}

fn parse_size(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (digits, unit) = match t.char_indices().find(|(_, c)| !c.is_ascii_digit()) {
        Some((i, _)) => t.split_at(i),
        None => (t, ""),
    };
    let n: u64 = digits
        .parse()
        .map_err(|_| format!("`{s}` is not a size (e.g. 500M, 2G)"))?;
    let shift = match unit.to_ascii_uppercase().trim_end_matches('B') {
        "" => 0,
        "K" => 10,
        "M" => 20,
        "G" => 30,
        _ => return Err(format!("`{s}`: the unit is K, M or G")),
    };
    n.checked_mul(1 << shift)
        .filter(|&v| v > 0)
        .ok_or_else(|| format!("`{s}` is not a usable size"))
}

pub fn serve(a: ServeArgs) -> CliResult {
    if !a.host.is_loopback() {
        eprintln!(
            "warning: listening on {}: other machines can open the page and every sequence \
             and video under {}",
            a.host,
            a.root.display()
        );
    }
    let cfg = amcf_serve::ServeConfig {
        root: a.root,
        host: a.host,
        port: a.port,
        max_upload: a.max_upload,
    };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async move {
        let shutdown = async {
            let _ = tokio::signal::ctrl_c().await;
        };
        let (addr, run) = amcf_serve::bind(cfg, shutdown).await?;
        // The URL on standard output (scripts read it), the rest on standard error.
        println!("http://{addr}/");
        eprintln!("amcf serve: open the URL above in a browser; Ctrl-C stops the server");
        run.await?;
        Ok(())
    })
}
