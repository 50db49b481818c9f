//! Files: atomic writes (temp file, then rename, so a reader never sees half a file and an
//! interrupted run leaves the previous version intact), particle CSVs and VTK snapshots, and
//! the short numbers of the tables written.

use std::io::Write;
use std::path::Path;

/// A number for a table (a factor, a mass in mg): three decimals at most, trailing zeros
/// dropped (2.9999999999999996 → 3, 0.6666… → 0.667, 2.5 → 2.5, 33.749999999999986 → 33.75).
pub fn short(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Write each `(name, bytes)` of `files` into the folder `out` (created if missing), each
/// atomically ([`write_atomic`]); an error names the folder.
pub fn write_files<B: AsRef<[u8]>>(out: &Path, files: &[(&str, B)]) -> Result<(), String> {
    let io = |e: std::io::Error| format!("{}: {e}", out.display());
    std::fs::create_dir_all(out).map_err(io)?;
    for (name, bytes) in files {
        write_atomic(&out.join(name), bytes.as_ref()).map_err(io)?;
    }
    Ok(())
}

/// Write `bytes` to `path` atomically: a temp file in the same folder, synced, then renamed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

/// One particle row for a file: position, velocity, density, pressure, kind and wet state.
pub struct ParticleRow<'a> {
    pub pos: &'a [f64],
    pub vel: &'a [f64],
    pub rho: f64,
    pub p: f64,
    pub kind: &'static str,
    pub wet: bool,
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// Particles as CSV in the SPEC format: `x,y[,z]` first, then `vx,…,rho,p,kind,wet`.
pub fn particles_csv<'a>(dim: usize, rows: impl Iterator<Item = ParticleRow<'a>>) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header: Vec<String> = AXES[..dim].iter().map(|s| s.to_string()).collect();
    header.extend(AXES[..dim].iter().map(|a| format!("v{a}")));
    header.extend(["rho", "p", "kind", "wet"].map(String::from));
    w.write_record(&header).expect("in-memory write");
    for r in rows {
        let mut rec: Vec<String> = r
            .pos
            .iter()
            .chain(r.vel)
            .map(|x| format!("{x:e}"))
            .collect();
        rec.push(format!("{}", r.rho));
        rec.push(format!("{}", r.p));
        rec.push(r.kind.to_string());
        rec.push(if r.wet { "1" } else { "0" }.to_string());
        w.write_record(&rec).expect("in-memory write");
    }
    w.into_inner().expect("in-memory write")
}

/// Particles as an ASCII VTK unstructured grid (.vtu) of vertices, for ParaView. Written by
/// hand: the format needed here is a few dozen lines, and no maintained crate writes it
/// without pulling in a large dependency tree.
pub fn particles_vtu<'a>(dim: usize, rows: impl Iterator<Item = ParticleRow<'a>>) -> Vec<u8> {
    let rows: Vec<ParticleRow> = rows.collect();
    let n = rows.len();
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    s.push_str(&format!("<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n"));
    let pad3 = |v: &[f64]| -> String {
        let mut a = [0.0; 3];
        a[..dim].copy_from_slice(&v[..dim]);
        format!("{:e} {:e} {:e}\n", a[0], a[1], a[2])
    };
    for r in &rows {
        s.push_str(&pad3(r.pos));
    }
    s.push_str("</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        s.push_str(&format!("{i}\n"));
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..n {
        s.push_str(&format!("{}\n", i + 1));
    }
    s.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in 0..n {
        s.push_str("1\n");
    }
    s.push_str("</DataArray>\n</Cells>\n<PointData>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for r in &rows {
        s.push_str(&pad3(r.vel));
    }
    for (name, f) in [("density", 0), ("pressure", 1)] {
        s.push_str(&format!(
            "</DataArray>\n<DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">\n"
        ));
        for r in &rows {
            s.push_str(&format!("{:e}\n", if f == 0 { r.rho } else { r.p }));
        }
    }
    s.push_str("</DataArray>\n<DataArray type=\"Int32\" Name=\"kind\" format=\"ascii\">\n");
    for r in &rows {
        let k = match (r.kind, r.wet) {
            ("fluid", _) => 0,
            (_, false) => 1,
            (_, true) => 2,
        };
        s.push_str(&format!("{k}\n"));
    }
    s.push_str("</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s.into_bytes()
}

/// Why a particle file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: malformed header `{header}`: it must start with x,y (2D) or x,y,z (3D)")]
    Header { path: String, header: String },
    #[error("{path}, line {line}: {msg}")]
    Row {
        path: String,
        line: u64,
        msg: String,
    },
}

/// A CSV reader over `text` that trims fields: the one way this tool reads its CSV inputs.
pub fn csv_reader(text: &str) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes())
}

/// Fluid positions from a particle CSV (SPEC format): the dimension comes from the header
/// (`x,y` is 2D, `x,y,z` is 3D); rows whose `kind` column says `wall` are skipped.
pub fn read_fluid_positions(path: &Path) -> Result<(usize, Vec<Vec<f64>>), ReadError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ReadError::Io {
        path: p.clone(),
        source: e,
    })?;
    let mut rdr = csv_reader(&text);
    let header = rdr
        .headers()
        .map_err(|e| ReadError::Header {
            path: p.clone(),
            header: e.to_string(),
        })?
        .clone();
    let cols: Vec<&str> = header.iter().collect();
    let dim = match cols.as_slice() {
        ["x", "y", "z", ..] => 3,
        ["x", "y", ..] => 2,
        _ => {
            return Err(ReadError::Header {
                path: p,
                header: cols.join(","),
            });
        }
    };
    let kind = cols.iter().position(|c| *c == "kind");
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| ReadError::Row {
            path: p.clone(),
            line: e.position().map_or(0, |q| q.line()),
            msg: e.to_string(),
        })?;
        let line = rec.position().map_or(0, |q| q.line());
        if kind.and_then(|k| rec.get(k)) == Some("wall") {
            continue;
        }
        let mut v = Vec::with_capacity(dim);
        for (d, col) in cols.iter().enumerate().take(dim) {
            let field = rec.get(d).unwrap_or("");
            let x: f64 = field.parse().map_err(|_| ReadError::Row {
                path: p.clone(),
                line,
                msg: format!("`{field}` in column {col} is not a number"),
            })?;
            if !x.is_finite() {
                return Err(ReadError::Row {
                    path: p.clone(),
                    line,
                    msg: format!("non-finite {col} = {field}"),
                });
            }
            v.push(x);
        }
        out.push(v);
    }
    Ok((dim, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_print_short() {
        assert_eq!(short(2.9999999999999996), "3");
        assert_eq!(short(2.0 / 3.0), "0.667");
        assert_eq!(short(2.5), "2.5");
        assert_eq!(short(1.0), "1");
        assert_eq!(short(0.5), "0.5");
        assert_eq!(short(33.749999999999986), "33.75");
        assert_eq!(short(-0.0001), "0");
    }

    #[test]
    fn atomic_write_replaces_whole_files() {
        let dir = std::env::temp_dir().join(format!("dropcal-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.txt");
        write_atomic(&f, b"one").unwrap();
        write_atomic(&f, b"two").unwrap();
        assert_eq!(std::fs::read(&f).unwrap(), b"two");
        let leftovers = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(leftovers, 1);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn csv_header_follows_the_spec() {
        let rows = [ParticleRow {
            pos: &[1.0, 2.0],
            vel: &[0.0, 0.0],
            rho: 1000.0,
            p: 0.0,
            kind: "fluid",
            wet: false,
        }];
        let s = String::from_utf8(particles_csv(2, rows.into_iter())).unwrap();
        assert!(s.starts_with("x,y,vx,vy,rho,p,kind,wet\n"), "{s}");
    }
}
