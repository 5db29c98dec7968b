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

const HTML: &str = "text/html; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";

/// Every file served, `/` the page itself.
pub const FILES: &[File] = &[
    File {
        path: "/",
        content_type: HTML,
        body: include_str!("../../web/index.html"),
    },
    File {
        path: "/panel.css",
        content_type: "text/css; charset=utf-8",
        body: include_str!("../../web/panel.css"),
    },
    File {
        path: "/rosbridge.js",
        content_type: JS,
        body: include_str!("../../web/rosbridge.js"),
    },
    File {
        path: "/frames.js",
        content_type: JS,
        body: include_str!("../../web/frames.js"),
    },
    File {
        path: "/map_view.js",
        content_type: JS,
        body: include_str!("../../web/map_view.js"),
    },
    File {
        path: "/teleop.js",
        content_type: JS,
        body: include_str!("../../web/teleop.js"),
    },
    File {
        path: "/panel.js",
        content_type: JS,
        body: include_str!("../../web/panel.js"),
    },
];

/// The file at `path` (`/index.html` is `/`).
pub fn find(path: &str) -> Option<&'static File> {
    let path = if path == "/index.html" { "/" } else { path };
    FILES.iter().find(|f| f.path == path)
}
