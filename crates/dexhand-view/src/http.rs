//! The little HTTP the viewer needs: `GET` and `HEAD` requests, one per connection (every
//! answer says `Connection: close`), each connection on its own thread, at most
//! [`MAX_CONNECTIONS`] at a time (more are answered 503 at once).
//!
//! Why not a general server: tiny_http queues a new connection behind busy keep-alive
//! connections when two arrive at once (its task pool can lose a wake-up), which left a
//! browser's mesh requests waiting until an idle connection closed. With one request per
//! connection and a thread each, no request waits for another; a client that sends its
//! request slowly is dropped after [`READ_TIMEOUT`], one that reads slowly holds only its
//! own thread, for at most [`WRITE_TIMEOUT`] per write.

use std::fs::File;
use std::io::{BufWriter, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

/// Connections answered at the same time.
pub const MAX_CONNECTIONS: usize = 64;
/// Longest wait for a request's head.
pub const READ_TIMEOUT: Duration = Duration::from_secs(10);
/// Longest wait for one write of an answer to a client.
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(60);
/// Largest request head (request line and headers).
const MAX_HEAD: usize = 16 * 1024;

/// A request: method, path (without the query) and `Host` header.
#[derive(Debug, Clone, PartialEq)]
pub struct HttpRequest {
    /// `GET`, `HEAD`, ...
    pub method: String,
    /// The path of the target (`/`, `/mesh/3`), without `?query`.
    pub path: String,
    /// The `Host` header, if any.
    pub host: Option<String>,
}

/// An answer's body.
pub enum Body {
    /// Bytes in memory.
    Bytes(Vec<u8>),
    /// A file, streamed (its length known).
    File(File, u64),
}

/// An answer.
pub struct HttpResponse {
    /// Status code.
    pub status: u16,
    /// Headers besides `Content-Length` and `Connection`.
    pub headers: Vec<(&'static str, String)>,
    /// Body.
    pub body: Body,
}

impl HttpResponse {
    /// A `text/plain` answer.
    pub fn text(status: u16, text: impl Into<String>) -> Self {
        Self {
            status,
            headers: vec![("Content-Type", "text/plain; charset=utf-8".into())],
            body: Body::Bytes(text.into().into_bytes()),
        }
    }

    /// Adds a header (builder style).
    pub fn with_header(mut self, name: &'static str, value: impl Into<String>) -> Self {
        self.headers.push((name, value.into()));
        self
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        _ => "",
    }
}

/// Reads one request head; `Err(status)` for a malformed one (0: the client went away or
/// timed out, answer nothing).
pub fn read_request(stream: &mut impl Read) -> Result<HttpRequest, u16> {
    let mut head = Vec::with_capacity(1024);
    let mut buf = [0u8; 2048];
    let end = loop {
        if let Some(i) = head.windows(4).position(|w| w == b"\r\n\r\n") {
            break i;
        }
        if head.len() > MAX_HEAD {
            return Err(431);
        }
        match stream.read(&mut buf) {
            Ok(0) | Err(_) => return Err(0),
            Ok(n) => head.extend_from_slice(&buf[..n]),
        }
    };
    let text = std::str::from_utf8(&head[..end]).map_err(|_| 400u16)?;
    let mut lines = text.split("\r\n");
    let mut first = lines.next().unwrap_or("").split(' ');
    let (Some(method), Some(target), Some(version), None) =
        (first.next(), first.next(), first.next(), first.next())
    else {
        return Err(400);
    };
    if !version.starts_with("HTTP/1.") || !target.starts_with('/') {
        return Err(400);
    }
    let host = lines
        .filter_map(|l| l.split_once(':'))
        .find(|(name, _)| name.trim().eq_ignore_ascii_case("host"))
        .map(|(_, v)| v.trim().to_string());
    Ok(HttpRequest {
        method: method.to_string(),
        path: target.split('?').next().unwrap_or("").to_string(),
        host,
    })
}

/// Writes `response` (without its body for `HEAD`).
///
/// # Errors
/// The client went away or stopped reading.
pub fn write_response(
    stream: &mut impl Write,
    response: HttpResponse,
    head_only: bool,
) -> std::io::Result<()> {
    let mut out = BufWriter::with_capacity(64 * 1024, stream);
    let length = match &response.body {
        Body::Bytes(b) => b.len() as u64,
        Body::File(_, n) => *n,
    };
    write!(
        out,
        "HTTP/1.1 {} {}\r\nContent-Length: {length}\r\nConnection: close\r\n",
        response.status,
        reason(response.status)
    )?;
    for (name, value) in &response.headers {
        write!(out, "{name}: {value}\r\n")?;
    }
    out.write_all(b"\r\n")?;
    if !head_only {
        match response.body {
            Body::Bytes(b) => out.write_all(&b)?,
            Body::File(f, n) => {
                let copied = std::io::copy(&mut f.take(n), &mut out)?;
                if copied != n {
                    return Err(std::io::Error::from(std::io::ErrorKind::UnexpectedEof));
                }
            }
        }
    }
    out.flush()
}

/// Accepts connections on `listener` forever, answering each on its own thread with
/// `answer` (at most [`MAX_CONNECTIONS`] at a time).
pub fn serve<F>(listener: &TcpListener, answer: F)
where
    F: Fn(&HttpRequest) -> HttpResponse + Sync,
{
    let active = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for stream in listener.incoming() {
            let Ok(mut stream) = stream else { continue };
            let _ = stream.set_read_timeout(Some(READ_TIMEOUT));
            let _ = stream.set_write_timeout(Some(WRITE_TIMEOUT));
            if active.fetch_add(1, Ordering::AcqRel) >= MAX_CONNECTIONS {
                active.fetch_sub(1, Ordering::AcqRel);
                let _ = stream.set_write_timeout(Some(Duration::from_secs(1)));
                let busy = HttpResponse::text(503, "busy: too many connections\n");
                let _ = write_response(&mut stream, busy, false);
                continue;
            }
            let (active, answer) = (&active, &answer);
            s.spawn(move || {
                handle(&mut stream, answer);
                active.fetch_sub(1, Ordering::AcqRel);
            });
        }
    });
}

fn handle<F>(stream: &mut TcpStream, answer: &F)
where
    F: Fn(&HttpRequest) -> HttpResponse,
{
    // a client that went away or stopped reading is not an error of the viewer
    let _ = match read_request(stream) {
        Ok(request) => {
            let head_only = request.method == "HEAD";
            let response = answer(&request);
            write_response(stream, response, head_only)
        }
        Err(0) => Ok(()),
        Err(status) => write_response(stream, HttpResponse::text(status, "bad request\n"), false),
    };
    let _ = stream.shutdown(std::net::Shutdown::Both);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn request_heads_are_read_and_bad_ones_refused() {
        let r = read_request(&mut &b"GET /mesh/2?x=1 HTTP/1.1\r\nhost: 127.0.0.1:80\r\n\r\n"[..]);
        assert_eq!(
            r,
            Ok(HttpRequest {
                method: "GET".into(),
                path: "/mesh/2".into(),
                host: Some("127.0.0.1:80".into())
            })
        );
        assert_eq!(
            read_request(&mut &b"GET / HTTP/1.0\r\n\r\n"[..])
                .unwrap()
                .host,
            None
        );
        assert_eq!(read_request(&mut &b"GET /\r\n\r\n"[..]), Err(400));
        assert_eq!(
            read_request(&mut &b"GET http://x/ HTTP/1.1\r\n\r\n"[..]),
            Err(400)
        );
        assert_eq!(
            read_request(&mut &b"GET / HTTP/1.1\r\n"[..]),
            Err(0),
            "cut short"
        );
        let long = format!("GET / HTTP/1.1\r\nX: {}\r\n\r\n", "a".repeat(20000));
        assert_eq!(read_request(&mut long.as_bytes()), Err(431));
    }

    #[test]
    fn answers_carry_their_length_and_close() {
        let mut out = Vec::new();
        let r = HttpResponse::text(404, "not found\n").with_header("X-A", "b");
        write_response(&mut out, r, false).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(
            text,
            "HTTP/1.1 404 Not Found\r\nContent-Length: 10\r\nConnection: close\r\nContent-Type: text/plain; charset=utf-8\r\nX-A: b\r\n\r\nnot found\n"
        );
        let mut out = Vec::new();
        write_response(&mut out, HttpResponse::text(200, "body"), true).unwrap();
        assert!(
            String::from_utf8(out).unwrap().ends_with("\r\n\r\n"),
            "HEAD: no body"
        );
    }
}
