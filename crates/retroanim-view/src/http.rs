//! Requests: the security checks every one of them passes first (Host, token), then the page,
//! its embedded files and the API (character list, GLB on request, uploads).
//!
//! | request | answer |
//! | --- | --- |
//! | `GET /?token=T`, `GET /t/T/` | the page |
//! | `GET /t/T/app.js`, `.../vendor/three/...` | an embedded file |
//! | `GET /t/T/api/characters` | every character and animation, JSON |
//! | `GET /t/T/api/glb?character=I&anim=ID&decode=engine\|precise&root=0\|1` | a GLB |
//! | `POST /t/T/api/upload?name=FILE.EXT` (the file as the body) | JSON, or 400 with the error line |
//!
//! A foreign or missing `Host` or a missing or wrong token is 403; anything else unknown
//! (including any path with `..`, `//` or a percent escape: paths are never decoded or
//! resolved, only compared with the known ones) is 404. No response carries a CORS header.

use crate::assets::{Asset, ASSETS, IMPORT_MAP, INDEX_HTML};
use crate::library::Library;
use crate::NamedFile;
use base64::Engine as _;
use bytes::Bytes;
use http_body_util::{BodyExt, Full, LengthLimitError, Limited};
use hyper::body::Body;
use hyper::header::{HeaderValue, CONTENT_LENGTH, HOST};
use hyper::http::request::Parts;
use hyper::{Method, Request, Response, StatusCode};
use retro_anim::DecodeMode;
use retro_anim_gltf::characters::error_chain;
use sha2::{Digest, Sha256};
use std::sync::{Arc, RwLock, RwLockReadGuard, RwLockWriteGuard};

/// An answer.
pub(crate) type Reply = Response<Full<Bytes>>;

/// What every connection shares.
pub(crate) struct Shared {
    library: RwLock<Library>,
    token: String,
    port: u16,
    max_upload: u64,
    /// The page's `Content-Security-Policy`.
    csp: String,
}

impl Shared {
    pub(crate) fn new(library: Library, token: String, port: u16, max_upload: u64) -> Self {
        let hash = base64::engine::general_purpose::STANDARD.encode(Sha256::digest(IMPORT_MAP));
        Shared {
            library: RwLock::new(library),
            token,
            port,
            max_upload,
            csp: format!(
                "default-src 'none'; script-src 'self' 'sha256-{hash}'; style-src 'self'; \
                 img-src 'self' data: blob:; connect-src 'self' blob:; base-uri 'self'; \
                 form-action 'none'; frame-ancestors 'none'"
            ),
        }
    }

    // A panic while holding the lock cannot leave the library half-changed (changes are
    // built first, then stored), so a poisoned lock is still good to use.
    fn read(&self) -> RwLockReadGuard<'_, Library> {
        self.library.read().unwrap_or_else(|e| e.into_inner())
    }

    fn write(&self) -> RwLockWriteGuard<'_, Library> {
        self.library.write().unwrap_or_else(|e| e.into_inner())
    }
}

fn reply(status: u16, content_type: &str, body: Vec<u8>, extra: &[(&str, &str)]) -> Reply {
    let mut b = Response::builder()
        .status(status)
        .header("Content-Type", content_type)
        .header("Cache-Control", "no-store")
        .header("X-Content-Type-Options", "nosniff")
        .header("Referrer-Policy", "no-referrer")
        .header("X-Frame-Options", "DENY");
    for (k, v) in extra {
        if let Ok(v) = HeaderValue::from_str(v) {
            b = b.header(*k, v);
        }
    }
    b.body(Full::new(Bytes::from(body))).unwrap_or_else(|_| {
        let mut r = Response::new(Full::new(Bytes::from_static(b"internal error\n")));
        *r.status_mut() = StatusCode::INTERNAL_SERVER_ERROR;
        r
    })
}

fn text(status: u16, body: &str) -> Reply {
    reply(
        status,
        "text/plain; charset=utf-8",
        body.as_bytes().to_vec(),
        &[],
    )
}

fn json(v: &serde_json::Value) -> Reply {
    reply(
        200,
        "application/json; charset=utf-8",
        v.to_string().into_bytes(),
        &[],
    )
}

fn not_found() -> Reply {
    text(404, "not found\n")
}

fn too_large(limit: u64) -> Reply {
    text(
        413,
        &format!("the file is larger than the {limit}-byte limit\n"),
    )
}

/// JSON text with every non-ASCII character escaped, so that it fits in a header.
fn ascii_json(v: &serde_json::Value) -> String {
    let mut out = String::new();
    for c in v.to_string().chars() {
        if c.is_ascii() && !c.is_ascii_control() {
            out.push(c);
        } else {
            let mut buf = [0u16; 2];
            for u in c.encode_utf16(&mut buf) {
                out.push_str(&format!("\\u{u:04x}"));
            }
        }
    }
    out
}

/// Equal without an early exit, so the time taken tells nothing about the token.
fn same(a: &str, b: &str) -> bool {
    a.len() == b.len() && a.bytes().zip(b.bytes()).fold(0u8, |x, (p, q)| x | (p ^ q)) == 0
}

/// `127.0.0.1:PORT` or `localhost:PORT`, any case.
fn loopback(authority: &[u8], port: u16) -> bool {
    let v = String::from_utf8_lossy(authority).to_ascii_lowercase();
    v == format!("127.0.0.1:{port}") || v == format!("localhost:{port}")
}

/// The request names this server under a loopback name (DNS rebinding gives another name):
/// exactly one `Host` header, and the same in an absolute-form target.
fn host_ok(parts: &Parts, port: u16) -> bool {
    let mut hosts = parts.headers.get_all(HOST).iter();
    let (Some(h), None) = (hosts.next(), hosts.next()) else {
        return false;
    };
    loopback(h.as_bytes(), port)
        && parts
            .uri
            .authority()
            .is_none_or(|a| loopback(a.as_str().as_bytes(), port))
}

/// The query's parameters, decoded.
fn params(query: &str) -> Vec<(String, String)> {
    form_urlencoded::parse(query.as_bytes())
        .map(|(k, v)| (k.into_owned(), v.into_owned()))
        .collect()
}

fn param<'a>(ps: &'a [(String, String)], key: &str) -> Option<&'a str> {
    ps.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

/// What a request asks for, once it passed the checks.
enum Route {
    Page,
    Asset(&'static Asset),
    Characters,
    Glb(Vec<(String, String)>),
    Upload(Vec<(String, String)>),
    Refuse(Reply),
}

/// The security checks, then which route: nothing here reads the body or does real work.
fn route(shared: &Shared, parts: &Parts) -> Route {
    if !host_ok(parts, shared.port) {
        return Route::Refuse(text(
            403,
            "forbidden: this server answers only to 127.0.0.1 and localhost\n",
        ));
    }
    let path = parts.uri.path();
    let ps = params(parts.uri.query().unwrap_or(""));
    let prefix = format!("/t/{}/", shared.token);
    let rest = if let Some(rest) = path.strip_prefix(&prefix) {
        rest
    } else if let Some(rest) = path
        .strip_prefix('/')
        .filter(|_| param(&ps, "token").is_some_and(|t| same(t, &shared.token)))
    {
        rest
    } else {
        return Route::Refuse(text(403, "forbidden: a valid token is required\n"));
    };
    let get = parts.method == Method::GET;
    match rest {
        "" if get => Route::Page,
        "api/characters" if get => Route::Characters,
        "api/glb" if get => Route::Glb(ps),
        "api/upload" if parts.method == Method::POST => Route::Upload(ps),
        "" | "api/characters" | "api/glb" | "api/upload" => {
            Route::Refuse(text(405, "method not allowed\n"))
        }
        p => match ASSETS.iter().find(|a| a.path == p) {
            Some(a) if get => Route::Asset(a),
            Some(_) => Route::Refuse(text(405, "method not allowed\n")),
            None => Route::Refuse(not_found()),
        },
    }
}

/// Problems listed in a GLB answer's `X-Retroanim-Problems` header, at most.
const MAX_PROBLEMS: usize = 20;

/// A piece of work for the blocking pool.
type Work = Box<dyn FnOnce(&Shared) -> Reply + Send>;

/// Answers one request. Real work (listing, GLBs, parsing uploads) runs on the blocking pool;
/// a panic there becomes a 500 and the server goes on.
pub(crate) async fn handle<B>(shared: Arc<Shared>, req: Request<B>) -> Reply
where
    B: Body<Data = Bytes>,
    B::Error: std::error::Error + Send + Sync + 'static,
{
    let (parts, body) = req.into_parts();
    let work: Work = match route(&shared, &parts) {
        Route::Refuse(r) => return r,
        Route::Asset(a) => return reply(200, a.content_type, a.bytes.to_vec(), &[]),
        Route::Page => return page(&shared),
        Route::Characters => Box::new(|s: &Shared| json(&s.write().characters_json())),
        Route::Glb(ps) => Box::new(move |s: &Shared| glb(s, &ps)),
        Route::Upload(ps) => {
            let limit = shared.max_upload;
            let declared = parts
                .headers
                .get(CONTENT_LENGTH)
                .and_then(|v| v.to_str().ok()?.parse::<u64>().ok());
            // Refused before the body is read; hyper then closes the connection.
            if declared.is_some_and(|n| n > limit) {
                return too_large(limit);
            }
            let cap = usize::try_from(limit).unwrap_or(usize::MAX);
            let bytes = match Limited::new(body, cap).collect().await {
                Ok(c) => c.to_bytes(),
                Err(e) if e.is::<LengthLimitError>() => return too_large(limit),
                Err(e) => return text(400, &format!("cannot read the upload: {e}\n")),
            };
            Box::new(move |s: &Shared| upload(s, &ps, bytes.to_vec()))
        }
    };
    let s = shared.clone();
    tokio::task::spawn_blocking(move || work(&s))
        .await
        .unwrap_or_else(|_| text(500, "internal error\n"))
}

fn page(shared: &Shared) -> Reply {
    let html = INDEX_HTML
        .replace("%BASE%", &format!("/t/{}/", shared.token))
        .replace("%IMPORTMAP%", IMPORT_MAP);
    reply(
        200,
        "text/html; charset=utf-8",
        html.into_bytes(),
        &[("Content-Security-Policy", &shared.csp)],
    )
}

/// Reads an id: decimal or `0x` hex.
fn id(s: &str) -> Option<u64> {
    match s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
        Some(h) => u64::from_str_radix(h, 16).ok(),
        None => s.parse().ok(),
    }
}

fn glb(shared: &Shared, ps: &[(String, String)]) -> Reply {
    let character = param(ps, "character").and_then(id);
    let anim = param(ps, "anim").and_then(id);
    let decode = match param(ps, "decode").unwrap_or("engine") {
        "engine" => DecodeMode::Engine,
        "precise" => DecodeMode::Precise,
        _ => return text(400, "decode must be engine or precise\n"),
    };
    let root = match param(ps, "root").unwrap_or("1") {
        "1" => true,
        "0" => false,
        _ => return text(400, "root must be 0 or 1\n"),
    };
    let (Some(c), Some(a)) = (
        character.and_then(|c| usize::try_from(c).ok()),
        anim.and_then(|a| u32::try_from(a).ok()),
    ) else {
        return not_found();
    };
    let Some(export) = shared.read().glb(c, a, decode, root) else {
        return not_found();
    };
    let mut problems: Vec<String> = export
        .failures
        .iter()
        .map(|f| error_chain(&f.error))
        .chain(export.warnings.iter().cloned())
        .collect();
    // A header has to stay small; the first few say what is wrong.
    if problems.len() > MAX_PROBLEMS {
        let more = problems.len() - MAX_PROBLEMS;
        problems.truncate(MAX_PROBLEMS);
        problems.push(format!("... and {more} more"));
    }
    match export.glb {
        Ok(bytes) => reply(
            200,
            "model/gltf-binary",
            bytes,
            &[
                ("X-Retroanim-Mesh", export.mesh.name()),
                ("X-Retroanim-Problems", &ascii_json(&problems.into())),
            ],
        ),
        Err(e) => text(422, &format!("{}\n", error_chain(&e))),
    }
}

fn upload(shared: &Shared, ps: &[(String, String)], bytes: Vec<u8>) -> Reply {
    let Some(name) = param(ps, "name").filter(|n| !n.is_empty()) else {
        return text(400, "the upload needs ?name=FILE\n");
    };
    // Only the name is kept, never a path: it labels the file in lists and errors.
    let name = name.rsplit(['/', '\\']).next().unwrap_or(name).to_string();
    let mut lib = shared.write();
    match lib.upload(NamedFile {
        name: name.clone(),
        bytes,
    }) {
        Ok(kind) => json(&serde_json::json!({
            "name": name,
            "kind": kind.name(),
            "generation": lib.generation(),
        })),
        Err(line) => text(400, &format!("{line}\n")),
    }
}
