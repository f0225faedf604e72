//! The web dashboard: a page at `/` and its scripts and style sheet under `/ui/`, all compiled
//! into the binary (no CDN, no build step, no file read at run time). Plain JavaScript modules,
//! one per page or concept (`ui/pages/*.js`, `ui/charts.js`, `ui/surface.js`), drawing their
//! plots as SVG; they read the API as any client does, with the token the login form keeps
//! for the session (and its cookie for `EventSource`, images and file links: see `api::auth`).

use crate::api::Shared;
use axum::Router;
use axum::extract::Path;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Redirect, Response};
use axum::routing::get;
use sha2::{Digest, Sha256};
use std::sync::OnceLock;

/// One embedded file.
#[derive(Debug)]
pub struct Asset {
    /// Its path under `/ui/`.
    pub path: &'static str,
    /// Its content type.
    pub content_type: &'static str,
    /// Its bytes.
    pub body: &'static str,
}

macro_rules! assets {
    ($($path:literal => $ty:expr),* $(,)?) => {
        /// Every file of the dashboard.
        pub const ASSETS: &[Asset] = &[$(Asset { path: $path, content_type: $ty, body: include_str!(concat!("ui/", $path)) }),*];
    };
}

const JS: &str = "text/javascript; charset=utf-8";

assets! {
    "index.html" => "text/html; charset=utf-8",
    "app.css" => "text/css; charset=utf-8",
    "favicon.svg" => "image/svg+xml",
    "app.js" => JS,
    "api.js" => JS,
    "dom.js" => JS,
    "format.js" => JS,
    "charts.js" => JS,
    "surface.js" => JS,
    "live.js" => JS,
    "widgets.js" => JS,
    "pages/login.js" => JS,
    "pages/campaigns.js" => JS,
    "pages/campaign.js" => JS,
    "pages/run.js" => JS,
    "pages/analysis.js" => JS,
    "pages/workers.js" => JS,
    "pages/submit.js" => JS,
}

/// What the page may load: only this server's own scripts, styles, images and API. The SVG the
/// scripts draw carries attributes, never inline styles or scripts.
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self'; \
     img-src 'self' data:; connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'none'; \
     frame-ancestors 'none'";

/// The embedded file at `path`.
pub fn asset(path: &str) -> Option<&'static Asset> {
    ASSETS.iter().find(|a| a.path == path)
}

/// An entity tag per file, computed once: the browser revalidates (`no-cache`) and gets 304
/// until the binary changes.
fn etag(a: &Asset) -> &'static str {
    static TAGS: OnceLock<Vec<String>> = OnceLock::new();
    let tags = TAGS.get_or_init(|| {
        ASSETS
            .iter()
            .map(|a| {
                let d = Sha256::digest(a.body.as_bytes());
                format!("\"{}\"", d[..8].iter().map(|b| format!("{b:02x}")).collect::<String>())
            })
            .collect()
    });
    let i = ASSETS.iter().position(|x| std::ptr::eq(x, a)).expect("an embedded asset");
    &tags[i]
}

fn serve(a: &'static Asset, headers: &HeaderMap) -> Response {
    let tag = etag(a);
    let fresh = headers.get(header::IF_NONE_MATCH).and_then(|v| v.to_str().ok()).is_some_and(|v| v == tag);
    let mut resp = if fresh { StatusCode::NOT_MODIFIED.into_response() } else { a.body.into_response() };
    let h = resp.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(a.content_type));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    h.insert(header::ETAG, HeaderValue::from_str(tag).expect("a hex tag"));
    h.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    if a.path == "index.html" {
        h.insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(CONTENT_SECURITY_POLICY));
        h.insert(header::REFERRER_POLICY, HeaderValue::from_static("no-referrer"));
    }
    resp
}

async fn index(headers: HeaderMap) -> Response {
    serve(asset("index.html").expect("index.html is embedded"), &headers)
}

async fn file(Path(path): Path<String>, headers: HeaderMap) -> Response {
    match asset(&path) {
        Some(a) => serve(a, &headers),
        None => (StatusCode::NOT_FOUND, "no such dashboard file\n").into_response(),
    }
}

/// The dashboard's routes: `/`, `/ui/…`, and `/ui` sent to `/`.
pub fn routes() -> Router<Shared> {
    Router::new()
        .route("/", get(index))
        .route("/ui", get(|| async { Redirect::permanent("/") }))
        .route("/ui/", get(|| async { Redirect::permanent("/") }))
        .route("/ui/{*path}", get(file))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_module_the_scripts_import_is_embedded() {
        // `import … from './x.js'` or `'../x.js'` in each script names a file of ASSETS.
        for a in ASSETS.iter().filter(|a| a.path.ends_with(".js")) {
            let dir = a.path.rsplit_once('/').map(|(d, _)| d).unwrap_or("");
            for line in a.body.lines().filter(|l| l.trim_start().starts_with("import ")) {
                let spec = line.split(['\'', '"']).nth(1).unwrap_or_else(|| panic!("{}: {line}", a.path));
                let mut parts: Vec<&str> = if dir.is_empty() { vec![] } else { dir.split('/').collect() };
                for seg in spec.split('/') {
                    match seg {
                        "." => {}
                        ".." => {
                            parts.pop();
                        }
                        s => parts.push(s),
                    }
                }
                let target = parts.join("/");
                assert!(asset(&target).is_some(), "{} imports {spec}, which is not embedded", a.path);
            }
        }
    }

    #[test]
    fn the_page_loads_nothing_from_elsewhere() {
        let index = asset("index.html").unwrap().body;
        for r in ["/ui/app.css", "/ui/app.js"] {
            assert!(index.contains(r), "{r}");
        }
        // The only absolute URL is the SVG namespace, which names, and loads nothing.
        for a in ASSETS {
            let rest = a.body.replace("http://www.w3.org/2000/svg", "");
            assert!(!rest.contains("http://") && !rest.contains("https://") && !rest.contains("//cdn"), "{}", a.path);
        }
    }
}
