//! `retroanim view`: a local web viewer for Metroid Prime characters and animations.
//!
//! [`serve`] loads archives (or loose ANIM files on a skeleton), starts an HTTP server on
//! 127.0.0.1 and serves one page (three.js, embedded in the binary) that lists every character
//! and animation, plays them, scrubs through them and inspects bones. The server turns a
//! character and one of its animations into a GLB on request
//! ([`retro_anim_gltf::characters`]); files dropped on the page are uploaded and parsed here.
//!
//! A local server is reachable by every web page the user opens, so every request must carry
//! the session's random token (as the query parameter `token` or the path prefix `/t/TOKEN/`),
//! its `Host` must be `127.0.0.1:PORT` or `localhost:PORT` (against DNS rebinding), requests
//! name only ids of resources already loaded (never a file-system path), uploads are limited in
//! size and no CORS header is ever sent.
//!
//! ```no_run
//! use retroanim_view::{serve, Inputs, NamedFile, ViewerOptions};
//! let pak = NamedFile::read("Metroid1.pak")?;
//! let inputs = Inputs { paks: vec![pak], ..Inputs::default() };
//! // Prints the URL, opens the browser, serves until Ctrl-C.
//! serve(&ViewerOptions::default(), inputs, &mut std::io::stdout())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod assets;
#[cfg(feature = "fuzzing")]
pub mod fuzzing;
mod http;
mod library;

pub use assets::vendored_three;
pub use library::{FileError, FileKind};

use std::fmt;
use std::io::Write;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;
use tokio::sync::watch;

/// How the viewer runs.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ViewerOptions {
    /// The port on 127.0.0.1; 0 (the default) picks a free one.
    pub port: u16,
    /// Open the default browser on the page (default true). A missing browser is not an error.
    pub open_browser: bool,
    /// The largest upload accepted, in bytes (default 1 GiB); larger ones get 413.
    pub max_upload: u64,
    /// Threads answering requests (default 4; building GLBs runs on a separate pool).
    pub threads: usize,
}

impl Default for ViewerOptions {
    fn default() -> Self {
        ViewerOptions {
            port: 0,
            open_browser: true,
            max_upload: 1 << 30,
            threads: 4,
        }
    }
}

/// A file's name (as errors show it) and bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NamedFile {
    /// The name errors and exports show (the path as the user gave it).
    pub name: String,
    /// The content.
    pub bytes: Vec<u8>,
}

impl NamedFile {
    /// Reads a file; the error names it (`PATH: cannot read: ...`).
    pub fn read(path: impl AsRef<std::path::Path>) -> Result<Self, ViewError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        std::fs::read(path)
            .map(|bytes| NamedFile {
                name: name.clone(),
                bytes,
            })
            .map_err(|source| ViewError::Read { file: name, source })
    }
}

/// What the viewer starts with; more can be dropped on the page.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Inputs {
    /// Game archives: every character of every ANCS in them, resources looked up across all.
    pub paks: Vec<NamedFile>,
    /// Loose animations, played on `skeleton` as one character named after the skeleton.
    pub anims: Vec<NamedFile>,
    /// The loose animations' skeleton (needed when `anims` is not empty).
    pub skeleton: Option<NamedFile>,
    /// The loose character's model (with `skin`; else the bone mesh).
    pub model: Option<NamedFile>,
    /// The loose character's skin rules (with `model`).
    pub skin: Option<NamedFile>,
    /// The game every file (and upload) is read as; None (the default): the game each file's
    /// bytes tell, so archives and files of both games can be viewed side by side.
    pub game: Option<retro_anim::Game>,
}

/// Why the viewer could not start or stopped.
#[derive(Debug)]
#[non_exhaustive]
pub enum ViewError {
    /// An input file cannot be read from disk.
    Read {
        /// The path.
        file: String,
        /// The system's error.
        source: std::io::Error,
    },
    /// An input file does not parse (the message is the CLI's one line for it).
    File(FileError),
    /// Loose animations were given without their skeleton.
    NoSkeleton,
    /// A model without a skin or a skin without a model.
    ModelWithoutSkin,
    /// The port cannot be bound.
    Bind {
        /// The address tried.
        address: String,
        /// The system's error.
        source: std::io::Error,
    },
    /// The server's threads cannot be started.
    Runtime(std::io::Error),
    /// The system's random source failed (no token can be made).
    Random(getrandom::Error),
    /// The Ctrl-C handler cannot be installed.
    Signal(ctrlc::Error),
    /// Writing the URL failed.
    Output(std::io::Error),
}

impl fmt::Display for ViewError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ViewError::Read { file, .. } => write!(f, "{file}: cannot read"),
            ViewError::File(e) => e.fmt(f),
            ViewError::NoSkeleton => write!(
                f,
                "animations need their skeleton: pass --skeleton CINF (or give PAK files)"
            ),
            ViewError::ModelWithoutSkin => {
                write!(f, "--model and --skin go together (the CMDL and its CSKR)")
            }
            ViewError::Bind { address, .. } => write!(f, "cannot listen on {address}"),
            ViewError::Runtime(_) => write!(f, "cannot start the server's threads"),
            ViewError::Random(_) => write!(f, "cannot make a session token"),
            ViewError::Signal(_) => write!(f, "cannot handle Ctrl-C"),
            ViewError::Output(_) => write!(f, "cannot print the URL"),
        }
    }
}

impl std::error::Error for ViewError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ViewError::Read { source, .. }
            | ViewError::Output(source)
            | ViewError::Bind { source, .. }
            | ViewError::Runtime(source) => Some(source),
            ViewError::File(e) => std::error::Error::source(e),
            ViewError::Random(e) => Some(e),
            ViewError::Signal(e) => Some(e),
            ViewError::NoSkeleton | ViewError::ModelWithoutSkin => None,
        }
    }
}

/// Stops a running [`Viewer`] from any thread.
#[derive(Debug, Clone)]
pub struct StopHandle(Arc<watch::Sender<bool>>);

impl StopHandle {
    /// Asks the server to stop; [`Viewer::wait`] returns once the requests in progress are
    /// answered (or after a short grace period).
    pub fn stop(&self) {
        self.0.send_replace(true);
    }
}

/// A running viewer: the server thread and what it has loaded.
pub struct Viewer {
    url: String,
    port: u16,
    token: String,
    stop: Arc<watch::Sender<bool>>,
    thread: JoinHandle<()>,
}

impl fmt::Debug for Viewer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Viewer").field("port", &self.port).finish()
    }
}

/// A stalled client's headers are given up after this long.
const HEADER_TIMEOUT: Duration = Duration::from_secs(30);
/// Requests in progress get this long to finish once the server is stopped.
const GRACE: Duration = Duration::from_secs(2);
/// The largest request head (request line and headers) read.
const MAX_HEAD: usize = 64 * 1024;

impl Viewer {
    /// Loads the inputs and starts serving on 127.0.0.1 (in a background thread).
    pub fn start(options: &ViewerOptions, inputs: Inputs) -> Result<Viewer, ViewError> {
        let library = library::Library::load(inputs)?;
        let token = new_token()?;
        let address = format!("127.0.0.1:{}", options.port);
        let bind = |source| ViewError::Bind {
            address: address.clone(),
            source,
        };
        let listener = std::net::TcpListener::bind(&address).map_err(bind)?;
        listener.set_nonblocking(true).map_err(bind)?;
        let port = listener.local_addr().map_err(bind)?.port();
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(options.threads.max(1))
            .max_blocking_threads(options.threads.max(1) * 2)
            .enable_all()
            .build()
            .map_err(ViewError::Runtime)?;
        let listener = {
            let _in_runtime = runtime.enter();
            tokio::net::TcpListener::from_std(listener).map_err(bind)?
        };
        let shared = Arc::new(http::Shared::new(
            library,
            token.clone(),
            port,
            options.max_upload,
        ));
        let (stop, stopped) = watch::channel(false);
        let thread = std::thread::spawn(move || {
            runtime.block_on(accept(listener, shared, stopped));
            // Work still running (a large export) does not hold the exit up for long.
            runtime.shutdown_timeout(GRACE);
        });
        Ok(Viewer {
            url: format!("http://127.0.0.1:{port}/?token={token}"),
            port,
            token,
            stop: Arc::new(stop),
            thread,
        })
    }

    /// The page's address with its token: `http://127.0.0.1:PORT/?token=TOKEN`.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// The session token every request must carry.
    pub fn token(&self) -> &str {
        &self.token
    }

    /// A handle that stops the server.
    pub fn stop_handle(&self) -> StopHandle {
        StopHandle(self.stop.clone())
    }

    /// Blocks until the server is stopped.
    pub fn wait(self) {
        // The thread only ends by the stop flag; request panics are caught per request.
        let _ = self.thread.join();
    }
}

/// Accepts connections until told to stop, then lets the open ones finish (briefly).
async fn accept(
    listener: tokio::net::TcpListener,
    shared: Arc<http::Shared>,
    mut stopped: watch::Receiver<bool>,
) {
    use hyper::server::conn::http1;
    use hyper_util::rt::{TokioIo, TokioTimer};
    let graceful = hyper_util::server::graceful::GracefulShutdown::new();
    loop {
        tokio::select! {
            accepted = listener.accept() => {
                let Ok((stream, _)) = accepted else {
                    // Out of descriptors or similar: try again shortly.
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                };
                let shared = shared.clone();
                let service = hyper::service::service_fn(move |req| {
                    let shared = shared.clone();
                    async move { Ok::<_, std::convert::Infallible>(http::handle(shared, req).await) }
                });
                let mut builder = http1::Builder::new();
                builder
                    .timer(TokioTimer::new())
                    .header_read_timeout(HEADER_TIMEOUT)
                    // Clients that close their side after the request still get the answer.
                    .half_close(true)
                    .max_buf_size(MAX_HEAD);
                let conn = graceful.watch(builder.serve_connection(TokioIo::new(stream), service));
                tokio::spawn(async move {
                    // A client that breaks the protocol or goes away ends only its connection.
                    let _ = conn.await;
                });
            }
            _ = stopped.wait_for(|s| *s) => break,
        }
    }
    drop(listener);
    let _ = tokio::time::timeout(GRACE, graceful.shutdown()).await;
}

/// A fresh 128-bit token, as 32 hex digits.
fn new_token() -> Result<String, ViewError> {
    let mut b = [0u8; 16];
    getrandom::fill(&mut b).map_err(ViewError::Random)?;
    Ok(b.iter().map(|x| format!("{x:02x}")).collect())
}

/// Asks the desktop to open `url` in the default browser; false when nothing could be started
/// (no desktop, no browser). Never waits for the browser.
pub fn open_browser(url: &str) -> bool {
    use std::process::{Command, Stdio};
    let mut cmd = if cfg!(target_os = "macos") {
        Command::new("open")
    } else if cfg!(windows) {
        let mut c = Command::new("cmd");
        c.args(["/C", "start", ""]);
        c
    } else {
        Command::new("xdg-open")
    };
    cmd.arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    match cmd.spawn() {
        Ok(mut child) => {
            // Reap it in the background so that no zombie is left while the server runs.
            std::thread::spawn(move || child.wait());
            true
        }
        Err(_) => false,
    }
}

/// Runs the viewer until Ctrl-C: loads the inputs, starts the server, writes the URL (with its
/// token) as the first line to `out`, opens the browser unless told not to, then serves.
pub fn serve(
    options: &ViewerOptions,
    inputs: Inputs,
    out: &mut dyn Write,
) -> Result<(), ViewError> {
    let viewer = Viewer::start(options, inputs)?;
    let stop = viewer.stop_handle();
    ctrlc::set_handler(move || stop.stop()).map_err(ViewError::Signal)?;
    writeln!(out, "{}", viewer.url())
        .and_then(|_| out.flush())
        .map_err(ViewError::Output)?;
    if options.open_browser && !open_browser(viewer.url()) {
        writeln!(
            out,
            "no browser could be started; open the address above (Ctrl-C stops the viewer)"
        )
        .and_then(|_| out.flush())
        .map_err(ViewError::Output)?;
    }
    viewer.wait();
    Ok(())
}
