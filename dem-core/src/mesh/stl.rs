//! STL reading and writing, ASCII and binary.
//!
//! Binary STL is an 80-byte header, a little-endian `u32` triangle count and 50 bytes per triangle
//! (normal and three corners as `f32`, then a `u16` attribute). ASCII STL is
//! `solid … facet normal … outer loop vertex… ×3 endloop endfacet … endsolid`. Many binary files
//! begin their header with the word `solid`, so the format is decided by the length: data whose
//! length is exactly `84 + 50 × count` is binary; otherwise data that starts with `solid` and holds
//! only text bytes is ASCII; anything else is binary of the wrong length and reported as such.
//!
//! Facet normals in the file are ignored: normals are recomputed from the winding, which is what
//! CAD exporters define them by. Parsing works on bytes (no IO); [`from_path`] reads a file.

use std::fmt::Write as _;
use std::path::Path;

use crate::math::Vec3;

use super::error::MeshError;
use super::trimesh::TriMesh;

/// The two encodings of STL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StlFormat {
    /// Text: `solid … endsolid`.
    Ascii,
    /// 80-byte header, count, 50 bytes per triangle.
    Binary,
}

const HEADER: usize = 80;
const PREFIX: usize = HEADER + 4;
const RECORD: usize = 50;

/// Which encoding `bytes` is in (see the module documentation for the rule).
pub fn detect(bytes: &[u8]) -> StlFormat {
    if let Some(declared) = declared_count(bytes)
        && expected_len(declared) == bytes.len() as u64
    {
        return StlFormat::Binary;
    }
    let text = bytes.iter().all(|&b| b >= 0x20 || matches!(b, b'\t' | b'\n' | b'\r' | 0x0b | 0x0c));
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(bytes.len());
    let solid = bytes[start..].len() >= 5 && bytes[start..start + 5].eq_ignore_ascii_case(b"solid");
    if text && solid { StlFormat::Ascii } else { StlFormat::Binary }
}

/// Parses STL (either encoding) into a mesh, welding the corners shared by neighbouring facets.
pub fn parse(bytes: &[u8]) -> Result<TriMesh, MeshError> {
    TriMesh::from_soup(&parse_soup(bytes)?)
}

/// Parses STL (either encoding) into its facets, three corners each, as stored.
pub fn parse_soup(bytes: &[u8]) -> Result<Vec<[Vec3; 3]>, MeshError> {
    match detect(bytes) {
        StlFormat::Ascii => parse_ascii(bytes),
        StlFormat::Binary => parse_binary(bytes),
    }
}

/// Reads and parses an STL file.
pub fn from_path(path: impl AsRef<Path>) -> Result<TriMesh, MeshError> {
    let path = path.as_ref();
    let bytes =
        std::fs::read(path).map_err(|e| MeshError::Io { path: path.display().to_string(), reason: e.to_string() })?;
    parse(&bytes)
}

fn declared_count(bytes: &[u8]) -> Option<u32> {
    let count = bytes.get(HEADER..PREFIX)?;
    Some(u32::from_le_bytes(count.try_into().expect("four bytes")))
}

fn expected_len(declared: u32) -> u64 {
    PREFIX as u64 + RECORD as u64 * declared as u64
}

/// Parses binary STL. The length must match the declared count exactly.
pub fn parse_binary(bytes: &[u8]) -> Result<Vec<[Vec3; 3]>, MeshError> {
    let declared = declared_count(bytes).ok_or(MeshError::NotStl { bytes: bytes.len() })?;
    let (expected, actual) = (expected_len(declared), bytes.len() as u64);
    if actual < expected {
        let first_incomplete = ((actual - PREFIX as u64) / RECORD as u64) as u32;
        return Err(MeshError::TruncatedBinary { declared, expected, actual, first_incomplete });
    }
    if actual > expected {
        return Err(MeshError::TrailingBinary { declared, expected, actual });
    }
    let f32_at = |offset: usize| f32::from_le_bytes(bytes[offset..offset + 4].try_into().expect("four bytes")) as f64;
    (0..declared)
        .map(|t| {
            // Skip the stored normal (12 bytes); read the three corners.
            let base = PREFIX + RECORD * t as usize + 12;
            let corners: [Vec3; 3] = std::array::from_fn(|k| {
                let o = base + 12 * k;
                Vec3::new(f32_at(o), f32_at(o + 4), f32_at(o + 8))
            });
            match corners.iter().position(|c| !c.iter().all(|x| x.is_finite())) {
                Some(k) => Err(MeshError::BinaryTriangle {
                    triangle: t,
                    reason: format!("corner {k} has a non-finite coordinate"),
                }),
                None => Ok(corners),
            }
        })
        .collect()
}

/// Where the ASCII parser is in the grammar.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    /// `solid [name]`.
    Solid,
    /// `facet normal x y z` or `endsolid [name]`.
    Facet,
    /// `outer loop`.
    OuterLoop,
    /// `vertex x y z` (this many read so far) or `endloop`.
    Vertex(usize),
    /// `endfacet`.
    EndFacet,
    /// Nothing, or another `solid`.
    AfterSolid,
}

/// Parses ASCII STL. Keywords are case-insensitive; a missing final `endsolid` is accepted (many
/// exporters omit it), a facet cut off by the end of the file is not.
pub fn parse_ascii(bytes: &[u8]) -> Result<Vec<[Vec3; 3]>, MeshError> {
    let mut facets = Vec::new();
    let mut corners = [Vec3::zeros(); 3];
    let mut state = Expect::Solid;
    let mut facet_line = 0;
    let mut last_line = 0;
    for (index, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = index + 1;
        let err = |reason: String| MeshError::AsciiSyntax { line, reason };
        let text = std::str::from_utf8(raw).map_err(|_| err("not UTF-8 text".into()))?;
        let mut tokens = text.split_whitespace();
        let Some(first) = tokens.next() else { continue };
        last_line = line;
        let keyword = first.to_ascii_lowercase();
        let no_more = |tokens: &mut std::str::SplitWhitespace, after: &str| match tokens.next() {
            Some(extra) => Err(err(format!("unexpected `{extra}` after `{after}`"))),
            None => Ok(()),
        };
        state = match (state, keyword.as_str()) {
            (Expect::Solid | Expect::AfterSolid, "solid") => Expect::Facet,
            (Expect::Facet, "facet") => {
                match tokens.next() {
                    Some(t) if t.eq_ignore_ascii_case("normal") => {}
                    other => {
                        return Err(err(format!("expected `facet normal`, found `facet {}`", other.unwrap_or(""))));
                    }
                }
                // The stored normal must be well formed but is not used (it may be zero or NaN).
                numbers(&mut tokens, "facet normal", false).map_err(err)?;
                no_more(&mut tokens, "facet normal x y z")?;
                facet_line = line;
                Expect::OuterLoop
            }
            (Expect::Facet, "endsolid") => Expect::AfterSolid,
            (Expect::OuterLoop, "outer") => {
                match tokens.next() {
                    Some(t) if t.eq_ignore_ascii_case("loop") => {}
                    other => return Err(err(format!("expected `outer loop`, found `outer {}`", other.unwrap_or("")))),
                }
                no_more(&mut tokens, "outer loop")?;
                Expect::Vertex(0)
            }
            (Expect::Vertex(k), "vertex") => {
                if k == 3 {
                    return Err(err(format!("the facet begun on line {facet_line} has more than three vertices")));
                }
                corners[k] = numbers(&mut tokens, "vertex", true).map_err(err)?;
                no_more(&mut tokens, "vertex x y z")?;
                Expect::Vertex(k + 1)
            }
            (Expect::Vertex(k), "endloop") => {
                if k != 3 {
                    return Err(err(format!("the facet begun on line {facet_line} has {k} vertices, not three")));
                }
                no_more(&mut tokens, "endloop")?;
                Expect::EndFacet
            }
            (Expect::EndFacet, "endfacet") => {
                no_more(&mut tokens, "endfacet")?;
                facets.push(corners);
                Expect::Facet
            }
            (state, _) => {
                let wanted = match state {
                    Expect::Solid => "`solid`",
                    Expect::Facet => "`facet normal` or `endsolid`",
                    Expect::OuterLoop => "`outer loop`",
                    Expect::Vertex(_) => "`vertex` or `endloop`",
                    Expect::EndFacet => "`endfacet`",
                    Expect::AfterSolid => "another `solid` or the end of the file",
                };
                return Err(err(format!("expected {wanted}, found `{first}`")));
            }
        };
    }
    match state {
        Expect::Facet | Expect::AfterSolid => Ok(facets),
        Expect::Solid => Err(MeshError::AsciiSyntax { line: 1, reason: "no `solid` line: the file is empty".into() }),
        _ => Err(MeshError::AsciiSyntax {
            line: last_line,
            reason: format!("the file ends inside the facet begun on line {facet_line}"),
        }),
    }
}

/// Three numbers from `tokens`; with `finite`, NaN and infinities are refused.
fn numbers(tokens: &mut std::str::SplitWhitespace, what: &str, finite: bool) -> Result<Vec3, String> {
    let mut v = Vec3::zeros();
    for k in 0..3 {
        let token = tokens.next().ok_or_else(|| format!("`{what}` needs three numbers, found {k}"))?;
        let x: f64 = token.parse().map_err(|_| format!("`{token}` in `{what}` is not a number"))?;
        if finite && !x.is_finite() {
            return Err(format!("`{token}` in `{what}` is not a finite number"));
        }
        v[k] = x;
    }
    Ok(v)
}

/// The mesh as ASCII STL under the solid name `name` (whitespace in it becomes `_`). Coordinates
/// are written in the shortest form that reads back to the same `f64`, so the round trip is exact.
pub fn write_ascii(mesh: &TriMesh, name: &str) -> String {
    let name: String = name.chars().map(|c| if c.is_whitespace() { '_' } else { c }).collect();
    let mut out = String::with_capacity(64 + 256 * mesh.triangle_count());
    let _ = writeln!(out, "solid {name}");
    for t in 0..mesh.triangle_count() as u32 {
        let n = mesh.normal(t);
        let _ = writeln!(out, "  facet normal {:e} {:e} {:e}", n.x, n.y, n.z);
        out.push_str("    outer loop\n");
        for p in mesh.triangle(t) {
            let _ = writeln!(out, "      vertex {:e} {:e} {:e}", p.x, p.y, p.z);
        }
        out.push_str("    endloop\n  endfacet\n");
    }
    let _ = writeln!(out, "endsolid {name}");
    out
}

/// The mesh as binary STL (coordinates rounded to `f32`, as the format stores them). The header
/// does not begin with `solid`, so no reader mistakes the file for ASCII.
pub fn write_binary(mesh: &TriMesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(PREFIX + RECORD * mesh.triangle_count());
    let mut header = [0u8; HEADER];
    let label = b"binary STL written by demcal";
    header[..label.len()].copy_from_slice(label);
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.triangle_count() as u32).to_le_bytes());
    for t in 0..mesh.triangle_count() as u32 {
        let n = mesh.normal(t);
        for p in std::iter::once(n).chain(mesh.triangle(t)) {
            for x in p.iter() {
                out.extend_from_slice(&(*x as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&0u16.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::generate::{cuboid, plate};

    const CUBE_ASCII: &str = "solid cube
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 1 0
  vertex 1 1 0
 endloop
endfacet
";

    fn corners(mesh: &TriMesh) -> Vec<[Vec3; 3]> {
        (0..mesh.triangle_count() as u32).map(|t| mesh.triangle(t)).collect()
    }

    fn f32_rounded(mesh: &TriMesh) -> Vec<[Vec3; 3]> {
        corners(mesh).iter().map(|t| t.map(|p| p.map(|x| x as f32 as f64))).collect()
    }

    #[test]
    fn ascii_and_binary_parse_to_the_same_mesh() {
        // Coordinates that are multiples of 1/8 are exact in f32, so both encodings hold them exactly.
        let mesh = plate(1.0, 0.5, 4, 2).unwrap();
        let from_ascii = parse(write_ascii(&mesh, "plate").as_bytes()).unwrap();
        let from_binary = parse(&write_binary(&mesh)).unwrap();
        assert_eq!(from_ascii, from_binary);
        assert_eq!(corners(&from_ascii), corners(&mesh));
        assert_eq!(from_ascii.vertex_count(), mesh.vertex_count());
    }

    #[test]
    fn ascii_round_trip_is_exact() {
        let mesh = cuboid(nalgebra::Vector3::new(0.1, 0.2 / 3.0, 0.3)).unwrap();
        let text = write_ascii(&mesh, "a box");
        assert!(text.starts_with("solid a_box\n") && text.ends_with("endsolid a_box\n"));
        assert_eq!(detect(text.as_bytes()), StlFormat::Ascii);
        assert_eq!(corners(&parse(text.as_bytes()).unwrap()), corners(&mesh));
    }

    #[test]
    fn binary_round_trip_keeps_single_precision() {
        let mesh = cuboid(nalgebra::Vector3::new(0.1, 0.2 / 3.0, 0.3)).unwrap();
        let bytes = write_binary(&mesh);
        assert_eq!(bytes.len(), 84 + 50 * 12);
        assert_eq!(detect(&bytes), StlFormat::Binary);
        let back = parse(&bytes).unwrap();
        assert_eq!(corners(&back), f32_rounded(&mesh));
        assert_eq!(back.vertex_count(), 8);
    }

    #[test]
    fn binary_whose_header_begins_with_solid_is_detected_by_its_length() {
        let mesh = cuboid(nalgebra::Vector3::new(0.5, 0.5, 0.5)).unwrap();
        let mut bytes = write_binary(&mesh);
        bytes[..HEADER].fill(b' ');
        bytes[..11].copy_from_slice(b"solid  cube");
        assert_eq!(detect(&bytes), StlFormat::Binary);
        assert_eq!(parse(&bytes).unwrap().triangle_count(), 12);
        // Truncated, it is still read as binary (it holds non-text bytes) and says where it stops.
        bytes.truncate(bytes.len() - 30);
        let e = parse(&bytes);
        assert!(matches!(e, Err(MeshError::TruncatedBinary { first_incomplete: 11, .. })), "{e:?}");
    }

    #[test]
    fn welding_a_parsed_cube_soup_leaves_eight_vertices() {
        let mesh = cuboid(nalgebra::Vector3::new(0.5, 0.5, 0.5)).unwrap();
        let soup = parse_soup(write_ascii(&mesh, "cube").as_bytes()).unwrap();
        assert_eq!(soup.len() * 3, 36);
        let welded = TriMesh::from_soup(&soup).unwrap();
        assert_eq!(welded.vertex_count(), 8);
        assert!(welded.is_closed());
    }

    #[test]
    fn truncated_binary_names_the_cut_triangle() {
        let bytes = write_binary(&plate(1.0, 1.0, 2, 2).unwrap());
        let cut = &bytes[..84 + 50 * 5 + 17];
        let e = parse(cut).unwrap_err();
        assert_eq!(e, MeshError::TruncatedBinary { declared: 8, expected: 484, actual: 351, first_incomplete: 5 });
        assert!(e.to_string().contains("triangle 5"), "{e}");
        let mut long = bytes.clone();
        long.extend_from_slice(&[0, 0, 0]);
        assert!(matches!(parse(&long), Err(MeshError::TrailingBinary { declared: 8, .. })));
        assert_eq!(parse(&bytes[..40]), Err(MeshError::NotStl { bytes: 40 }));
    }

    #[test]
    fn non_finite_binary_coordinate_names_the_triangle() {
        let mut bytes = write_binary(&plate(1.0, 1.0, 2, 2).unwrap());
        let at = 84 + 50 * 3 + 12 + 12 + 4; // triangle 3, corner 1, y
        bytes[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        assert_eq!(
            parse(&bytes),
            Err(MeshError::BinaryTriangle { triangle: 3, reason: "corner 1 has a non-finite coordinate".into() })
        );
    }

    #[test]
    fn malformed_ascii_line_names_the_line_and_reason() {
        let bad_number = CUBE_ASCII.replace("vertex 0 1 0", "vertex 0 1 zero");
        let e = parse(bad_number.as_bytes()).unwrap_err();
        assert_eq!(e, MeshError::AsciiSyntax { line: 5, reason: "`zero` in `vertex` is not a number".into() });
        assert!(e.to_string().starts_with("ASCII STL line 5:"), "{e}");

        let cases = [
            (CUBE_ASCII.replace("  vertex 1 1 0\n", ""), 6, "has 2 vertices"),
            (CUBE_ASCII.replace(" endloop", "  vertex 1 1 1\n endloop"), 7, "more than three vertices"),
            (CUBE_ASCII.replace("outer loop", "outer lop"), 3, "expected `outer loop`"),
            (CUBE_ASCII.replace("vertex 0 0 0", "vertex 0 0"), 4, "needs three numbers"),
            (CUBE_ASCII.replace("vertex 0 0 0", "vertex 0 0 inf"), 4, "not a finite number"),
            (CUBE_ASCII.replace("vertex 0 0 0", "vertex 0 0 0 0"), 4, "unexpected `0`"),
            (
                CUBE_ASCII.replace("endfacet\n", "endfacet\nfacet normal 0 0 1\n outer loop\n"),
                10,
                "ends inside the facet begun on line 9",
            ),
            (CUBE_ASCII.replace("endfacet\n", "endfacet\nendsolid\nvertex 1 2 3\n"), 10, "expected another `solid`"),
        ];
        for (text, line, reason) in cases {
            match parse(text.as_bytes()) {
                Err(MeshError::AsciiSyntax { line: l, reason: r }) => {
                    assert_eq!(l, line, "{r}");
                    assert!(r.contains(reason), "line {l}: {r}");
                }
                other => panic!("expected a syntax error for {text:?}, got {other:?}"),
            }
        }
    }

    #[test]
    fn ascii_accepts_loose_layout_and_several_solids() {
        let text = "  SOLID part one\r\n\r\n facet NORMAL 0 0 nan\r\n OUTER LOOP\r\n vertex 0 0 0\r\n vertex 1 0 0\r\n \
                    vertex 0 1 0\r\n ENDLOOP\r\n ENDFACET\r\nendsolid part one\r\nsolid two\nfacet normal 0 0 1\n\
                    outer loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\n";
        assert_eq!(detect(text.as_bytes()), StlFormat::Ascii);
        let mesh = parse(text.as_bytes()).unwrap();
        assert_eq!(mesh.triangle_count(), 2);
        assert_eq!(mesh.vertex_count(), 4);
    }

    #[test]
    fn ascii_without_facets_is_an_empty_mesh() {
        assert_eq!(parse(b"solid nothing\nendsolid nothing\n"), Err(MeshError::Empty));
    }

    #[test]
    fn from_path_reads_a_file_and_names_a_missing_one() {
        let mesh = plate(1.0, 1.0, 3, 3).unwrap();
        let path = std::env::temp_dir().join(format!("demcal-mesh-stl-test-{}.stl", std::process::id()));
        std::fs::write(&path, write_binary(&mesh)).unwrap();
        let read = from_path(&path);
        std::fs::remove_file(&path).unwrap();
        assert_eq!(corners(&read.unwrap()), f32_rounded(&mesh));
        match from_path(&path) {
            Err(MeshError::Io { path: p, .. }) => assert!(p.contains("demcal-mesh-stl-test")),
            other => panic!("expected an IO error, got {other:?}"),
        }
    }
}
