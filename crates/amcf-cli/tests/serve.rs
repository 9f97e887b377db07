//! `amcf serve` as a command: it listens on loopback unless told otherwise, prints its URL,
//! serves the page, and rejects bad options in one line.

mod common;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Command, Stdio};

use common::{amcf, assert_clean_failure};

#[test]
fn serve_listens_on_loopback_and_serves_the_page() {
    let t = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_amcf"))
        .args(["serve", "--root", t.path().to_str().unwrap(), "--port", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line.trim().to_string();
    let addr = url
        .strip_prefix("http://")
        .and_then(|s| s.strip_suffix('/'))
        .unwrap_or_else(|| panic!("not a URL: {url:?}"))
        .to_string();
    assert!(addr.starts_with("127.0.0.1:"), "{addr}");
    let mut s = TcpStream::connect(&addr).unwrap();
    write!(
        s,
        "GET / HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut resp = String::new();
    s.read_to_string(&mut resp).unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(resp.starts_with("HTTP/1.1 200"), "{resp}");
    assert!(resp.contains("<canvas id=\"canvas\""));
}

#[test]
fn serve_rejects_bad_options() {
    let t = tempfile::tempdir().unwrap();
    let o = amcf(&["serve", "--max-upload", "lots"], t.path());
    assert_clean_failure(&o, &["lots"]);
    let o = amcf(
        &["serve", "--root", "no/such/folder", "--port", "0"],
        t.path(),
    );
    assert_clean_failure(&o, &["no/such/folder"]);
}
