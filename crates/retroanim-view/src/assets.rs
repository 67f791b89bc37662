//! The page's files, embedded in the binary: our page (HTML, CSS, JS) and three.js's
//! unmodified release files (pinned by `package.json` / `package-lock.json`, copied under
//! `assets/vendor/three/` with their original paths so that their relative imports resolve).

/// One file the server sends.
pub(crate) struct Asset {
    /// Its path under the session's base (`/t/TOKEN/`).
    pub path: &'static str,
    /// The `Content-Type`.
    pub content_type: &'static str,
    /// The bytes.
    pub bytes: &'static [u8],
}

const JS: &str = "text/javascript; charset=utf-8";

/// The page; `%BASE%` becomes the session's base path.
pub(crate) const INDEX_HTML: &str = include_str!("../assets/index.html");

/// The import map inside [`INDEX_HTML`] (its Content-Security-Policy hash is of this text).
pub(crate) const IMPORT_MAP: &str = include_str!("../assets/importmap.json");

macro_rules! three {
    ($path:literal, $type:expr) => {
        Asset {
            path: concat!("vendor/three/", $path),
            content_type: $type,
            bytes: include_bytes!(concat!("../assets/vendor/three/", $path)),
        }
    };
}

/// Every file besides the page, by path.
pub(crate) const ASSETS: &[Asset] = &[
    Asset {
        path: "app.js",
        content_type: JS,
        bytes: include_bytes!("../assets/app.js"),
    },
    Asset {
        path: "app.css",
        content_type: "text/css; charset=utf-8",
        bytes: include_bytes!("../assets/app.css"),
    },
    three!("LICENSE", "text/plain; charset=utf-8"),
    three!("build/three.module.js", JS),
    three!("build/three.core.js", JS),
    three!("examples/jsm/controls/OrbitControls.js", JS),
    three!("examples/jsm/loaders/GLTFLoader.js", JS),
    three!("examples/jsm/utils/BufferGeometryUtils.js", JS),
    three!("examples/jsm/utils/SkeletonUtils.js", JS),
];

/// The three.js files the page embeds, each with its path inside the `three` npm package
/// (`build/three.module.js`, `LICENSE`, ...): they must equal that package's files byte for
/// byte.
pub fn vendored_three() -> Vec<(&'static str, &'static [u8])> {
    ASSETS
        .iter()
        .filter_map(|a| Some((a.path.strip_prefix("vendor/three/")?, a.bytes)))
        .collect()
}
