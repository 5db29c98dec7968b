//! A small HTTP/1.1 responder for the page's few static files and
//! `/config.json`: `GET` and `HEAD` only, one request per connection, no
//! request bodies. hyper would bring a server stack (connection handling,
//! keep-alive, body streaming) that none of this needs; the responder below
//! is short enough to read whole, and runs on the rosbridge server's tokio
//! runtime.

use std::time::Duration;

use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::watch;

use crate::edges::panel::files;

/// The longest request head read, bytes.
const MAX_HEAD: usize = 8 << 10;

/// How long a client may take to send its request.
const READ_TIMEOUT: Duration = Duration::from_secs(5);

/// A response: status line, type and body.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Response {
    /// Status code.
    pub status: u16,
    /// Reason phrase.
    pub reason: &'static str,
    /// `Content-Type`.
    pub content_type: &'static str,
    /// Body (left out of the bytes sent for `HEAD`).
    pub body: String,
    /// Whether the body is sent.
    pub with_body: bool,
}

impl Response {
    fn text(status: u16, reason: &'static str, body: &str) -> Response {
        Response {
            status,
            reason,
            content_type: "text/plain; charset=utf-8",
            body: format!("{body}\n"),
            with_body: true,
        }
    }

    /// The bytes sent.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = format!(
            "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\n\
             Cache-Control: no-cache\r\nX-Content-Type-Options: nosniff\r\n\
             Content-Security-Policy: default-src 'self'; connect-src 'self' ws: wss:; img-src 'self' data:\r\n\
             {}Connection: close\r\n\r\n",
            self.status,
            self.reason,
            self.content_type,
            self.body.len(),
            if self.status == 405 {
                "Allow: GET, HEAD\r\n"
            } else {
                ""
            },
        )
        .into_bytes();
        if self.with_body {
            out.extend_from_slice(self.body.as_bytes());
        }
        out
    }
}

/// The answer to a request whose head is `head`; `config` is
/// `/config.json`'s body.
pub fn respond(head: &str, config: &str) -> Response {
    let mut parts = head.lines().next().unwrap_or("").split(' ');
    let (Some(method), Some(target), Some(version), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Response::text(400, "Bad Request", "bad request line");
    };
    if !version.starts_with("HTTP/1.") {
        return Response::text(400, "Bad Request", "HTTP/1.x only");
    }
    let with_body = match method {
        "GET" => true,
        "HEAD" => false,
        _ => return Response::text(405, "Method Not Allowed", "GET or HEAD"),
    };
    let path = target.split(['?', '#']).next().unwrap_or("");
    let found = if path == "/config.json" {
        Some(Response {
            status: 200,
            reason: "OK",
            content_type: "application/json",
            body: config.to_string(),
            with_body,
        })
    } else {
        files::find(path).map(|f| Response {
            status: 200,
            reason: "OK",
            content_type: f.content_type,
            body: f.body.to_string(),
            with_body,
        })
    };
    found.unwrap_or_else(|| Response {
        with_body,
        ..Response::text(404, "Not Found", &format!("no {path} here"))
    })
}

/// Accepts connections until `stop`, answering each on its own task.
pub async fn serve(listener: TcpListener, config: String, mut stop: watch::Receiver<bool>) {
    let config: std::sync::Arc<str> = config.into();
    loop {
        tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => {
                    tokio::spawn(answer(stream, std::sync::Arc::clone(&config)));
                }
                Err(e) => eprintln!("navtwin panel: accept: {e}"),
            },
            _ = stop.changed() => return,
        }
    }
}

async fn answer(mut stream: TcpStream, config: std::sync::Arc<str>) {
    let response = match tokio::time::timeout(READ_TIMEOUT, read_head(&mut stream)).await {
        Ok(Some(head)) => respond(&head, &config),
        Ok(None) => Response::text(400, "Bad Request", "no complete request head"),
        Err(_) => return,
    };
    let _ = stream.write_all(&response.to_bytes()).await;
    let _ = stream.shutdown().await;
}

/// Reads up to the blank line that ends a request head (none when the
/// client stops early or sends more than [`MAX_HEAD`] bytes).
async fn read_head(stream: &mut TcpStream) -> Option<String> {
    let mut head = Vec::new();
    let mut buf = [0u8; 1024];
    while !head.windows(4).any(|w| w == b"\r\n\r\n") {
        let n = stream.read(&mut buf).await.ok()?;
        if n == 0 || head.len() + n > MAX_HEAD {
            return None;
        }
        head.extend_from_slice(&buf[..n]);
    }
    String::from_utf8(head).ok()
}
