//! The page's files, compiled in from `web/`: plain HTML, CSS and
//! JavaScript modules, no build step and nothing fetched at run time.

/// One file of the page.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct File {
    /// Its path on the server.
    pub path: &'static str,
    /// Its `Content-Type`.
    pub content_type: &'static str,
    /// Its text.
    pub body: &'static str,
}

const JS: &str = "text/javascript; charset=utf-8";

/// The file `web/NAME`, served as `/NAME`.
macro_rules! web {
    ($name:literal, $type:expr) => {
        File {
            path: concat!("/", $name),
            content_type: $type,
            body: include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/web/", $name)),
        }
    };
}

/// Every file served, `/` the page itself.
pub const FILES: &[File] = &[
    File {
        path: "/",
        ..web!("index.html", "text/html; charset=utf-8")
    },
    web!("panel.css", "text/css; charset=utf-8"),
    web!("rosbridge.js", JS),
    web!("frames.js", JS),
    web!("map_view.js", JS),
    web!("teleop.js", JS),
    web!("panel.js", JS),
];

/// The file at `path` (`/index.html` is `/`).
pub fn find(path: &str) -> Option<&'static File> {
    let path = if path == "/index.html" { "/" } else { path };
    FILES.iter().find(|f| f.path == path)
}
