//! `dexhand view DIR`: serves the page on 127.0.0.1 only.
//!
//! One route: `GET /` (or `/index.html`) answers the self-contained page, rebuilt from the
//! folder on each request (so a reload shows a re-run). Everything else is 404; requests
//! whose `Host` is not this loopback address are refused (403), so a web page elsewhere
//! cannot read the run through a DNS name pointing at 127.0.0.1.

use crate::page::render_page;
use crate::run_folder::ViewerData;
use crate::ViewError;
use std::net::{Ipv4Addr, SocketAddr, TcpListener};
use std::path::{Path, PathBuf};
use tiny_http::{Header, Method, Request, Response, Server};

/// A bound viewer server for one run folder.
pub struct ViewServer {
    server: Server,
    dir: PathBuf,
    addr: SocketAddr,
}

/// `Content-Security-Policy` of the page: inline styles and scripts only, no fetch, no
/// image, font or frame from anywhere (the page needs none).
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:; connect-src 'none'; base-uri 'none'; form-action 'none'";

fn header(name: &str, value: &str) -> Header {
    Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("static ASCII header")
}

impl ViewServer {
    /// Checks that `dir` is a run folder (loading it once), then binds `127.0.0.1:port`
    /// (`port` 0: a free port chosen by the system).
    ///
    /// # Errors
    /// What [`ViewerData::load`] finds; [`ViewError::PortInUse`] when the port is taken;
    /// [`ViewError::Bind`] for other socket errors.
    pub fn bind(dir: &Path, port: u16) -> Result<Self, ViewError> {
        ViewerData::load(dir)?;
        let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, port)).map_err(|source| {
            if source.kind() == std::io::ErrorKind::AddrInUse {
                ViewError::PortInUse { port }
            } else {
                ViewError::Bind { port, source }
            }
        })?;
        let addr = listener
            .local_addr()
            .map_err(|source| ViewError::Bind { port, source })?;
        let server = Server::from_listener(listener, None).map_err(|e| ViewError::Bind {
            port,
            source: std::io::Error::other(e.to_string()),
        })?;
        Ok(Self {
            server,
            dir: dir.to_path_buf(),
            addr,
        })
    }

    /// The bound address (127.0.0.1 and the port).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }

    /// Answers requests until the process ends.
    pub fn serve_forever(&self) {
        for request in self.server.incoming_requests() {
            self.answer(request);
        }
    }

    fn host_allowed(&self, request: &Request) -> bool {
        let port = self.addr.port();
        request
            .headers()
            .iter()
            .find(|h| h.field.equiv("Host"))
            .is_some_and(|h| {
                let v = h.value.as_str();
                v == format!("127.0.0.1:{port}") || v == format!("localhost:{port}")
            })
    }

    fn answer(&self, request: Request) {
        let path = request.url().split('?').next().unwrap_or("").to_string();
        let response = if !self.host_allowed(&request) {
            Response::from_string("forbidden: this viewer answers only to 127.0.0.1\n")
                .with_status_code(403)
        } else if !matches!(request.method(), Method::Get | Method::Head) {
            Response::from_string("method not allowed\n").with_status_code(405)
        } else if path == "/" || path == "/index.html" {
            match ViewerData::load(&self.dir).and_then(|d| render_page(&d)) {
                Ok(html) => Response::from_string(html)
                    .with_header(header("Content-Type", "text/html; charset=utf-8"))
                    .with_header(header("Content-Security-Policy", CONTENT_SECURITY_POLICY)),
                Err(e) => {
                    Response::from_string(format!("dexhand view: {e}\n")).with_status_code(500)
                }
            }
        } else {
            Response::from_string("not found\n").with_status_code(404)
        };
        let response = response
            .with_header(header("Cache-Control", "no-store"))
            .with_header(header("X-Content-Type-Options", "nosniff"));
        // a client that went away is not an error of the viewer
        let _ = request.respond(response);
    }
}
