//! A small writer for VTK XML image data (`.vti`, cell data as raw appended little-endian binary)
//! and the ParaView collection (`.pvd`) that lists snapshots with their times.
//!
//! Layout of a `.vti`: XML header with one `<DataArray format="appended" offset=...>` per array,
//! then `<AppendedData encoding="raw">_` followed by, per array, a little-endian `UInt64` byte count
//! and the `Float64` values (components interleaved, direction x fastest).

use std::fmt::Write as _;

/// One cell-data array of a snapshot.
pub struct CellArray<'a> {
    /// Array name as viewers show it.
    pub name: &'a str,
    /// Components per cell (1 for a scalar, 3 for a vector).
    pub components: usize,
    /// Values, `components` per cell, cells in flat order (x fastest).
    pub values: Vec<f64>,
}

/// Geometry of a uniform grid of cells: counts per direction, low corner and cubic cell size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Image {
    /// Cells per direction (1 in z for a 2D grid).
    pub cells: [usize; 3],
    /// Low corner (m).
    pub origin: [f64; 3],
    /// Cell side (m).
    pub spacing: f64,
}

/// Escapes the five XML special characters of an attribute value.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// The bytes of a `.vti` file holding `arrays` as cell data on `image`, with the simulated `time`
/// (s) as field data `TimeValue`, and `units` (e.g. `velocity m/s, pressure Pa`) in a comment.
pub fn image_data(image: &Image, time: f64, units: &str, arrays: &[CellArray]) -> Vec<u8> {
    let cells: usize = image.cells.iter().product();
    // A 2D grid is one cell thick in z: its points span 0..0 there.
    let ext: Vec<String> = image
        .cells
        .iter()
        .enumerate()
        .map(|(d, &n)| {
            if d == 2 && n == 1 {
                "0 0".into()
            } else {
                format!("0 {n}")
            }
        })
        .collect();
    let extent = ext.join(" ");
    let [ox, oy, oz] = image.origin;
    let h = image.spacing;
    let mut xml = String::new();
    xml.push_str("<?xml version=\"1.0\"?>\n");
    let _ = writeln!(
        xml,
        "<!-- burstcoast flow snapshot; units: {} -->",
        units.replace("--", "-")
    );
    xml.push_str(
        "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    );
    let _ = writeln!(
        xml,
        "  <ImageData WholeExtent=\"{extent}\" Origin=\"{ox:e} {oy:e} {oz:e}\" Spacing=\"{h:e} {h:e} {h:e}\">"
    );
    let mut offset = 0usize;
    let mut blocks: Vec<&[f64]> = Vec::new();
    let _ = writeln!(
        xml,
        "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"appended\" offset=\"0\"/>\n    </FieldData>"
    );
    let time_block = [time];
    blocks.push(&time_block);
    offset += 8 + 8;
    let _ = writeln!(
        xml,
        "    <Piece Extent=\"{extent}\">\n      <PointData/>\n      <CellData>"
    );
    for a in arrays {
        debug_assert_eq!(a.values.len(), a.components * cells);
        let _ = writeln!(
            xml,
            "        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{offset}\"/>",
            escape(a.name),
            a.components
        );
        blocks.push(&a.values);
        offset += 8 + 8 * a.values.len();
    }
    xml.push_str(
        "      </CellData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n_",
    );
    let mut out = xml.into_bytes();
    out.reserve(offset + 64);
    for b in blocks {
        out.extend_from_slice(&((b.len() * 8) as u64).to_le_bytes());
        for v in b {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
    out
}

/// One entry of a `.pvd` collection: simulated time (s), part and file path relative to the `.pvd`.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Step at which it was written; the file name ends in it (`…-00000017.vti`).
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Which of the datasets of one instant it is (the level of a refined grid; 0 otherwise).
    pub part: usize,
    /// Path relative to the collection file.
    pub file: String,
}

/// The text of a `.pvd` collection listing `snapshots` in order.
pub fn collection(snapshots: &[Snapshot]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for snap in snapshots {
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{:e}\" part=\"{}\" file=\"{}\"/>",
            snap.time,
            snap.part,
            escape(&snap.file)
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}

/// Reads back the entries of a collection written by [`collection`], the step from each file name;
/// lines it does not recognise are skipped, so a damaged file yields fewer snapshots rather than an error.
pub fn read_collection(text: &str) -> Vec<Snapshot> {
    let attr = |line: &str, name: &str| -> Option<String> {
        let start = line.find(&format!(" {name}=\""))? + name.len() + 3;
        let len = line[start..].find('"')?;
        Some(line[start..start + len].to_string())
    };
    text.lines()
        .filter(|l| l.trim_start().starts_with("<DataSet"))
        .filter_map(|l| {
            let file = attr(l, "file")?.replace("&amp;", "&");
            let digits = file.strip_suffix(".vti")?.rsplit('-').next()?;
            Some(Snapshot {
                step: digits.parse().ok()?,
                time: attr(l, "timestep")?.parse().ok()?,
                part: attr(l, "part").map_or(Some(0), |p| p.parse().ok())?,
                file,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appended_blocks_follow_their_offsets() {
        let image = Image {
            cells: [2, 3, 1],
            origin: [0.0, -1.0, 0.0],
            spacing: 0.5,
        };
        let p: Vec<f64> = (0..6).map(f64::from).collect();
        let bytes = image_data(
            &image,
            1.5,
            "p Pa",
            &[CellArray {
                name: "pressure",
                components: 1,
                values: p.clone(),
            }],
        );
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("WholeExtent=\"0 2 0 3 0 0\""));
        assert!(text.contains(
            "Name=\"pressure\" NumberOfComponents=\"1\" format=\"appended\" offset=\"16\""
        ));
        let start = bytes.windows(2).position(|w| w == b"\n_").unwrap() + 2;
        let block = &bytes[start + 16..];
        assert_eq!(u64::from_le_bytes(block[..8].try_into().unwrap()), 48);
        let third = f64::from_le_bytes(block[8 + 16..8 + 24].try_into().unwrap());
        assert_eq!(third, 2.0);
    }

    #[test]
    fn collections_read_back() {
        let snaps = vec![
            Snapshot {
                step: 0,
                time: 0.0,
                part: 0,
                file: "fields/step-00000000.vti".into(),
            },
            Snapshot {
                step: 17,
                time: 0.125,
                part: 0,
                file: "fields/step-00000017.vti".into(),
            },
            Snapshot {
                step: 17,
                time: 0.125,
                part: 1,
                file: "fields/level-1/step-00000017.vti".into(),
            },
        ];
        assert_eq!(read_collection(&collection(&snaps)), snaps);
    }
}
