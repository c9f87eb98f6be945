//! `dexhand view DIR` and `dexhand view FILE.jsonl`: serves the page on 127.0.0.1 only.
//!
//! Routes: `GET /` (or `/index.html`) answers the page, rebuilt from the folder or the
//! retargeted run's files ([`ViewSource`]) on each request (so a reload shows a re-run); `GET /mesh/N` answers mesh file `N` of the model
//! file's mesh table ([`crate::meshes`]), and nothing else is readable: there is no path in
//! the URL to resolve. Everything else is 404; requests whose `Host` is not this loopback
//! address are refused (403), so a web page elsewhere cannot read the run through a DNS name
//! pointing at 127.0.0.1. An error body says what failed ([`ViewError::public_message`]),
//! never what a file holds; the full error goes to stderr.
//!
//! Each connection is answered on its own thread ([`crate::http`]), so a slow client (a
//! large mesh to a slow reader) does not hold up the others.

use crate::http::{serve, Body, HttpRequest, HttpResponse};
use crate::page::{render_page, PageKind, SERVED_POLICY};
use crate::source::ViewSource;
use crate::visuals::ModelGeometry;
use crate::ViewError;
use std::net::{Ipv4Addr, SocketAddr, TcpListener};
use std::path::Path;

/// A bound viewer server for one run folder or retargeted run.
pub struct ViewServer {
    listener: TcpListener,
    source: ViewSource,
    addr: SocketAddr,
    geometry: Option<ModelGeometry>,
    notes: Vec<String>,
}

/// `Content-Security-Policy` of the served page (see [`SERVED_POLICY`]).
pub const CONTENT_SECURITY_POLICY: &str = SERVED_POLICY;

impl ViewServer {
    /// Checks that `dir` is a run folder (loading it once), then binds `127.0.0.1:port`
    /// (`port` 0: a free port chosen by the system).
    ///
    /// # Errors
    /// As [`ViewServer::bind_with`].
    pub fn bind(dir: &Path, port: u16) -> Result<Self, ViewError> {
        Self::bind_with(dir, port, None)
    }

    /// As [`ViewServer::bind`], with the visuals of a model file on the page.
    ///
    /// # Errors
    /// As [`ViewServer::bind_source`].
    pub fn bind_with(
        dir: &Path,
        port: u16,
        geometry: Option<ModelGeometry>,
    ) -> Result<Self, ViewError> {
        Self::bind_source(ViewSource::Folder(dir.to_path_buf()), port, geometry)
    }

    /// Checks that `source` loads, then binds `127.0.0.1:port` (`port` 0: a free port).
    ///
    /// # Errors
    /// What [`ViewSource::load`] finds; [`ViewError::PortInUse`] when the port is taken;
    /// [`ViewError::Bind`] for other socket errors.
    pub fn bind_source(
        source: ViewSource,
        port: u16,
        geometry: Option<ModelGeometry>,
    ) -> Result<Self, ViewError> {
        let notes = source.load(geometry.as_ref())?.notes;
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
        Ok(Self {
            listener,
            source,
            addr,
            geometry,
            notes,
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

    /// What was left out of the visuals and why (as of binding).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Answers requests until the process ends.
    pub fn serve_forever(&self) {
        serve(&self.listener, |request| {
            self.answer(request)
                .with_header("Cache-Control", "no-store")
                .with_header("X-Content-Type-Options", "nosniff")
        });
    }

    fn host_allowed(&self, request: &HttpRequest) -> bool {
        let port = self.addr.port();
        request
            .host
            .as_deref()
            .is_some_and(|v| v == format!("127.0.0.1:{port}") || v == format!("localhost:{port}"))
    }

    fn error(&self, what: &str, e: &ViewError) -> HttpResponse {
        eprintln!("dexhand view: {what}: {e}");
        HttpResponse::text(
            e.http_status(),
            format!("dexhand view: {}\n", e.public_message()),
        )
    }

    fn page(&self) -> HttpResponse {
        match self
            .source
            .load(self.geometry.as_ref())
            .and_then(|d| render_page(&d, PageKind::Served))
        {
            Ok(html) => HttpResponse {
                status: 200,
                headers: vec![
                    ("Content-Type", "text/html; charset=utf-8".into()),
                    ("Content-Security-Policy", CONTENT_SECURITY_POLICY.into()),
                ],
                body: Body::Bytes(html.into_bytes()),
            },
            Err(e) => self.error("GET /", &e),
        }
    }

    fn mesh(&self, index: &str) -> HttpResponse {
        let not_found = || HttpResponse::text(404, "not found\n");
        let Some(table) = self.geometry.as_ref().map(|g| &g.meshes) else {
            return not_found();
        };
        // digits only: "/mesh/0/../x" or "/mesh/+1" name nothing
        let Some(i) = index
            .bytes()
            .all(|b| b.is_ascii_digit())
            .then(|| index.parse::<usize>().ok())
            .flatten()
            .filter(|&i| i < table.len())
        else {
            return not_found();
        };
        let opened = table
            .open(i)
            .and_then(|f| f.metadata().map(|m| (f, m.len())));
        match opened {
            Ok((file, length)) => HttpResponse {
                status: 200,
                headers: vec![("Content-Type", "application/octet-stream".into())],
                body: Body::File(file, length),
            },
            Err(e) => {
                eprintln!("dexhand view: GET /mesh/{i}: {e}");
                let status = if e.kind() == std::io::ErrorKind::PermissionDenied {
                    403
                } else {
                    500
                };
                HttpResponse::text(
                    status,
                    format!(
                        "dexhand view: the mesh file {} cannot be read\n",
                        table.info()[i].name
                    ),
                )
            }
        }
    }

    fn answer(&self, request: &HttpRequest) -> HttpResponse {
        let path = request.path.as_str();
        if !self.host_allowed(request) {
            HttpResponse::text(403, "forbidden: this viewer answers only to 127.0.0.1\n")
        } else if !matches!(request.method.as_str(), "GET" | "HEAD") {
            HttpResponse::text(405, "method not allowed\n")
        } else if path == "/" || path == "/index.html" {
            self.page()
        } else if let Some(index) = path.strip_prefix("/mesh/") {
            self.mesh(index)
        } else {
            HttpResponse::text(404, "not found\n")
        }
    }
}
