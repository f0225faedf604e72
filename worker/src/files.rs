//! Which of a trial's files go to the server, and in what form.
//!
//! The pictures (`*.svg`) and `result.json` go as they are; the final particle state `final.vtk`
//! goes gzip-compressed as `final.vtk.gz` (VTK text shrinks about fourfold). Anything else the
//! trial wrote (phase folders of VTK series) stays on the worker and is deleted with the job's
//! folder. A file larger than the limit after compression is left out with a warning: the result
//! is worth more than its picture.

use flate2::Compression;
use flate2::write::GzEncoder;
use std::fs::File;
use std::io;
use std::path::Path;

/// A file of the trial's to upload.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Planned {
    /// Its path relative to the trial's output folder.
    pub(crate) source: String,
    /// The name it is uploaded under.
    pub(crate) name: String,
    /// Whether it is gzip-compressed on the way.
    pub(crate) gzip: bool,
}

/// A file ready to send.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Upload {
    /// The name it is uploaded under.
    pub(crate) name: String,
    /// Its bytes, compressed where planned.
    pub(crate) body: Vec<u8>,
}

/// The files of a report's list that are uploaded, in the report's order.
pub(crate) fn select(report_files: &[String]) -> Vec<Planned> {
    report_files
        .iter()
        .filter(|f| plain_name(f))
        .filter_map(|f| {
            let (name, gzip) = match f.as_str() {
                "final.vtk" => ("final.vtk.gz".to_string(), true),
                "result.json" => (f.clone(), false),
                _ if f.ends_with(".svg") => (f.clone(), false),
                _ => return None,
            };
            Some(Planned { source: f.clone(), name, gzip })
        })
        .collect()
}

/// A single file name that is safe in a URL path and on any file system: no folders, no hidden
/// files, only letters, digits, `.`, `_` and `-`.
fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name.bytes().all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'))
}

/// Reads (and compresses) the planned files from `dir`, leaving out with a warning any that is
/// missing, unreadable or larger than `max_bytes` as sent.
pub(crate) fn prepare(dir: &Path, planned: &[Planned], max_bytes: u64) -> Vec<Upload> {
    let mut uploads = Vec::new();
    for p in planned {
        let path = dir.join(&p.source);
        let body = match read(&path, p.gzip, max_bytes) {
            Ok(Some(body)) => body,
            Ok(None) => {
                tracing::warn!(file = %p.name, limit_bytes = max_bytes, "file larger than --max-file-mib; not uploaded");
                continue;
            }
            Err(e) => {
                tracing::warn!(file = %path.display(), error = %e, "cannot read file; not uploaded");
                continue;
            }
        };
        uploads.push(Upload { name: p.name.clone(), body });
    }
    uploads
}

/// The file's bytes as sent, or `None` when they would exceed `max_bytes`.
fn read(path: &Path, gzip: bool, max_bytes: u64) -> io::Result<Option<Vec<u8>>> {
    let body = if gzip {
        gzip_file(path)?
    } else {
        // Checked before reading, so a huge file is never loaded.
        if std::fs::metadata(path)?.len() > max_bytes {
            return Ok(None);
        }
        std::fs::read(path)?
    };
    Ok((body.len() as u64 <= max_bytes).then_some(body))
}

/// A file gzip-compressed in memory, at the default level (a good ratio for VTK text at a
/// fraction of the trial's time).
pub(crate) fn gzip_file(path: &Path) -> io::Result<Vec<u8>> {
    let mut encoder = GzEncoder::new(Vec::new(), Compression::default());
    io::copy(&mut File::open(path)?, &mut encoder)?;
    encoder.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::read::GzDecoder;
    use std::io::Read;
    use std::path::PathBuf;

    /// A fresh folder under the system's temporary folder, removed when dropped.
    struct Scratch(PathBuf);

    impl Scratch {
        fn new() -> Scratch {
            let dir = std::env::temp_dir().join(format!("demcal-worker-test-{}", uuid::Uuid::new_v4()));
            std::fs::create_dir_all(&dir).unwrap();
            Scratch(dir)
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn names(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn gzip_of_a_file_round_trips() {
        let dir = Scratch::new();
        let text: String = (0..5000).map(|i| format!("{i} {:.6} 0.0 1.0\n", i as f64 * 0.001)).collect();
        let path = dir.0.join("final.vtk");
        std::fs::write(&path, &text).unwrap();
        let gz = gzip_file(&path).unwrap();
        assert!(gz.len() < text.len() / 2, "{} bytes from {}", gz.len(), text.len());
        let mut back = String::new();
        GzDecoder::new(&gz[..]).read_to_string(&mut back).unwrap();
        assert_eq!(back, text);
    }

    #[test]
    fn pictures_result_and_compressed_final_state_are_selected() {
        let files = names(&["pile.svg", "final.vtk", "lift/", "fill/", "result.json"]);
        let planned = select(&files);
        let got: Vec<(&str, &str, bool)> =
            planned.iter().map(|p| (p.source.as_str(), p.name.as_str(), p.gzip)).collect();
        assert_eq!(
            got,
            [
                ("pile.svg", "pile.svg", false),
                ("final.vtk", "final.vtk.gz", true),
                ("result.json", "result.json", false)
            ]
        );
    }

    #[test]
    fn phase_folders_snapshots_and_unsafe_names_are_not_selected() {
        let files =
            names(&["lift/", "lift/step_0001.vtk", "snap.vtk", "../etc.svg", ".hidden.svg", "a b.svg", "x.csv"]);
        assert_eq!(select(&files), []);
    }

    #[test]
    fn a_file_over_the_limit_after_compression_is_left_out_and_the_others_kept() {
        let dir = Scratch::new();
        std::fs::write(dir.0.join("slide.svg"), vec![b'x'; 2000]).unwrap();
        std::fs::write(dir.0.join("result.json"), b"{}\n").unwrap();
        // Repetitive VTK text compresses far below its size: under the limit once compressed.
        std::fs::write(dir.0.join("final.vtk"), "0.0 0.0 0.0\n".repeat(1000)).unwrap();
        let planned = select(&names(&["slide.svg", "final.vtk", "result.json"]));
        let sent = prepare(&dir.0, &planned, 1000);
        let got: Vec<&str> = sent.iter().map(|u| u.name.as_str()).collect();
        assert_eq!(got, ["final.vtk.gz", "result.json"]);
        assert!(sent.iter().all(|u| u.body.len() <= 1000));
        assert_eq!(sent[1].body, b"{}\n");
    }

    #[test]
    fn a_compressed_file_over_the_limit_is_left_out() {
        let dir = Scratch::new();
        // Random-looking bytes barely compress.
        let mut rng = crate::jitter::Rng::seeded(5);
        let noise: Vec<u8> = (0..4000).map(|_| (rng.unit() * 256.0) as u8).collect();
        std::fs::write(dir.0.join("final.vtk"), noise).unwrap();
        assert_eq!(prepare(&dir.0, &select(&names(&["final.vtk"])), 1000), []);
        assert_eq!(prepare(&dir.0, &select(&names(&["final.vtk"])), 10_000).len(), 1);
    }

    #[test]
    fn a_missing_file_is_left_out() {
        let dir = Scratch::new();
        assert_eq!(prepare(&dir.0, &select(&names(&["pile.svg"])), 1 << 20), []);
    }
}
