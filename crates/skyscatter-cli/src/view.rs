//! `skyscatter view`: serve the web viewer, embedded in the binary at build time (`build.rs`),
//! at `http://127.0.0.1:PORT/`, and open it in a browser.
//!
//! The server listens on the loopback interface only and answers only with its embedded files:
//! a request is looked up by its exact path in that list, never on the file system, so no path
//! can escape it; anything else is a 404. Only GET and HEAD are answered.

use crate::cli::ViewArgs;
use skyscatter::Error;
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Ipv4Addr, TcpListener, TcpStream};
use std::sync::atomic::Ordering;
use std::time::Duration;

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/viewer_files.rs"));
}

/// The command that builds the viewer into `crates/skyscatter-web/dist`, named when it is missing.
pub const BUILD_COMMAND: &str = "scripts/build-web.sh";

/// The longest request head read; the viewer's requests are a few hundred bytes.
const MAX_HEAD_BYTES: usize = 16 * 1024;

pub fn run(a: ViewArgs) -> Result<(), Error> {
    if embedded::FILES.is_empty() {
        return Err(Error::Output(format!(
            "the web viewer is not built into this binary: run {BUILD_COMMAND}, then rebuild skyscatter (cargo build --release)"
        )));
    }
    let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, a.port))
        .map_err(|e| Error::invalid("--port", a.port, format!("a free port on 127.0.0.1 (binding failed: {e})")))?;
    let port = listener.local_addr().map(|s| s.port()).unwrap_or(a.port);
    let url = format!("http://127.0.0.1:{port}/");
    println!("skyscatter view: serving the web viewer at {url} (Ctrl-C stops)");
    let _ = std::io::stdout().flush();
    if !a.no_open && !open_browser(&url) {
        println!("skyscatter view: no browser opener found; open {url} yourself");
    }
    // Non-blocking accept, so that Ctrl-C (which main turns into CANCEL) ends the loop.
    listener.set_nonblocking(true).map_err(|e| Error::Output(format!("127.0.0.1:{port}: {e}")))?;
    while !crate::CANCEL.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, _)) => {
                std::thread::spawn(move || {
                    let _ = serve(stream, embedded::FILES);
                });
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => std::thread::sleep(Duration::from_millis(20)),
            Err(_) => std::thread::sleep(Duration::from_millis(20)),
        }
    }
    Ok(())
}

/// Start the platform's URL opener; false when there is none.
fn open_browser(url: &str) -> bool {
    use std::process::{Command, Stdio};
    let candidates: &[(&str, &[&str])] = if cfg!(target_os = "macos") {
        &[("open", &[])]
    } else if cfg!(windows) {
        &[("cmd", &["/C", "start", ""])]
    } else {
        &[("xdg-open", &[]), ("sensible-browser", &[])]
    };
    candidates.iter().any(|(program, args)| {
        Command::new(program)
            .args(*args)
            .arg(url)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .is_ok()
    })
}

/// One response: status line, content type and body.
#[derive(Debug, PartialEq)]
struct Response {
    status: &'static str,
    content_type: &'static str,
    body: &'static [u8],
    /// HEAD: the headers of the GET response without its body.
    head_only: bool,
}

fn content_type(path: &str) -> &'static str {
    match path.rsplit('.').next() {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript; charset=utf-8",
        Some("css") => "text/css; charset=utf-8",
        // instantiateStreaming requires this type.
        Some("wasm") => "application/wasm",
        Some("json") => "application/json",
        Some("png") => "image/png",
        Some("svg") => "image/svg+xml",
        _ => "application/octet-stream",
    }
}

/// The answer to a request line (`GET /path HTTP/1.1`) from `files`.
fn respond(request_line: &str, files: &'static [(&'static str, &'static [u8])]) -> Response {
    let error = |status, body: &'static str| Response {
        status,
        content_type: "text/plain; charset=utf-8",
        body: body.as_bytes(),
        head_only: false,
    };
    let mut parts = request_line.split_ascii_whitespace();
    let (Some(method), Some(target)) = (parts.next(), parts.next()) else {
        return error("400 Bad Request", "bad request\n");
    };
    if method != "GET" && method != "HEAD" {
        return error("405 Method Not Allowed", "only GET and HEAD\n");
    }
    // The query (the viewer's state) and any fragment do not name a file.
    let path = target.split(['?', '#']).next().unwrap_or("");
    let Some(path) = path.strip_prefix('/') else {
        return error("404 Not Found", "not found\n");
    };
    let path = if path.is_empty() { "index.html" } else { path };
    match files.iter().find(|(name, _)| *name == path) {
        Some((name, body)) => {
            Response { status: "200 OK", content_type: content_type(name), body, head_only: method == "HEAD" }
        }
        None => Response { head_only: method == "HEAD", ..error("404 Not Found", "not found\n") },
    }
}

fn serve(stream: TcpStream, files: &'static [(&'static str, &'static [u8])]) -> std::io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_read_timeout(Some(Duration::from_secs(10)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut request_line = String::new();
    reader.by_ref().take(MAX_HEAD_BYTES as u64).read_line(&mut request_line)?;
    // Read (and ignore) the headers, up to the blank line.
    let mut read = request_line.len();
    loop {
        let mut line = String::new();
        let n = reader.by_ref().take((MAX_HEAD_BYTES - read.min(MAX_HEAD_BYTES)) as u64).read_line(&mut line)?;
        read += n;
        if n == 0 || line == "\r\n" || line == "\n" || read >= MAX_HEAD_BYTES {
            break;
        }
    }
    let r = respond(request_line.trim_end(), files);
    let mut out = stream;
    write!(
        out,
        "HTTP/1.1 {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-cache\r\n\
         X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        r.status,
        r.content_type,
        r.body.len()
    )?;
    if !r.head_only {
        out.write_all(r.body)?;
    }
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    static FILES: &[(&str, &[u8])] =
        &[("index.html", b"<!doctype html>"), ("pkg/skyscatter_web_bg.wasm", b"\0asm"), ("viewer.js", b"//")];

    #[test]
    fn the_root_is_the_page_and_the_query_is_ignored() {
        for line in ["GET / HTTP/1.1", "GET /?preset=mars&sun_el=4 HTTP/1.1", "GET /index.html#x HTTP/1.1"] {
            let r = respond(line, FILES);
            assert_eq!(r.status, "200 OK", "{line}");
            assert_eq!(r.body, b"<!doctype html>");
            assert_eq!(r.content_type, "text/html; charset=utf-8");
        }
    }

    #[test]
    fn wasm_is_served_as_wasm() {
        let r = respond("GET /pkg/skyscatter_web_bg.wasm HTTP/1.1", FILES);
        assert_eq!((r.status, r.content_type), ("200 OK", "application/wasm"));
    }

    #[test]
    fn anything_else_is_a_404_and_no_path_escapes() {
        for target in [
            "/missing.js",
            "/../Cargo.toml",
            "/pkg/../index.html",
            "/%2e%2e/Cargo.toml",
            "//etc/passwd",
            "/./index.html",
            "index.html",
            "/pkg/",
            "/etc/passwd",
        ] {
            let r = respond(&format!("GET {target} HTTP/1.1"), FILES);
            assert_eq!(r.status, "404 Not Found", "{target}");
            assert_eq!(r.body, b"not found\n");
        }
    }

    #[test]
    fn only_get_and_head_are_answered() {
        assert_eq!(respond("POST / HTTP/1.1", FILES).status, "405 Method Not Allowed");
        assert_eq!(respond("garbage", FILES).status, "400 Bad Request");
        let head = respond("HEAD / HTTP/1.1", FILES);
        assert_eq!((head.status, head.head_only), ("200 OK", true));
    }
}
