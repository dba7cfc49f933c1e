//! The OBJ loader's speed and memory, measured by the scaling run: the torus of the triangle
//! series written as an OBJ file (positions and normals, `f v//vn` faces, six decimals, as
//! exporters write them), then loaded with [`load_obj`], timed, with the process's peak
//! resident memory during the load against the size of the meshes it returns.

use super::report::io_error;
use super::timing::ms_since;
use fiatlux::scene::obj::load_obj;
use fiatlux::scene::presets::scaling_torus;
use fiatlux::scene::Mesh;
use fiatlux::Result;
use serde::Serialize;
use std::io::Write as _;
use std::path::Path;
use std::time::Instant;

/// One load of the loader measurement.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LoaderRecord {
    /// Triangles in the file.
    pub triangles: u64,
    /// Size of the file, bytes.
    pub file_bytes: u64,
    /// Wall time of `load_obj` (reading, parsing, triangulating, building the meshes), ms.
    pub load_ms: f64,
    /// `file_bytes` over `load_ms`, in MB (10^6 bytes) per second.
    pub mb_per_s: f64,
    /// Bytes of the meshes loaded (positions, normals, triangles, polygon-edge bits).
    pub scene_bytes: u64,
    /// Peak resident memory of the process during the load above its resident memory before
    /// it, bytes; `None` where the system does not report it (Linux's /proc does).
    pub peak_bytes: Option<u64>,
    /// `peak_bytes` over `scene_bytes`.
    pub peak_over_scene: Option<f64>,
}

/// Bytes a mesh's data takes.
fn mesh_bytes(m: &Mesh) -> u64 {
    (m.positions.len() * 12 + m.normals.len() * 12 + m.triangles.len() * 12 + m.polygon_edges.len())
        as u64
}

/// Writes `mesh` to `path` as an OBJ file with positions, normals and `f v//vn` faces.
fn write_obj(mesh: &Mesh, path: &Path) -> Result<u64> {
    let file = std::fs::File::create(path).map_err(|e| io_error(path, e))?;
    let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
    let mut write = || -> std::io::Result<()> {
        for p in &mesh.positions {
            writeln!(w, "v {:.6} {:.6} {:.6}", p.x, p.y, p.z)?;
        }
        for n in &mesh.normals {
            writeln!(w, "vn {:.6} {:.6} {:.6}", n.x, n.y, n.z)?;
        }
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| i + 1);
            writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
        }
        w.flush()
    };
    write().map_err(|e| io_error(path, e))?;
    Ok(std::fs::metadata(path)
        .map_err(|e| io_error(path, e))?
        .len())
}

/// A `Vm*` line of /proc/self/status, in bytes.
fn proc_status(field: &str) -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with(field))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Resets the peak resident memory (VmHWM) to the current resident memory; false where the
/// system does not allow it.
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Writes the torus of `triangles` triangles to a file in `dir`, loads it, and removes it.
pub(super) fn measure(triangles: u64, dir: &Path) -> Result<LoaderRecord> {
    let scene = scaling_torus(triangles, 1.0);
    let mesh = scene.objects[0].mesh.clone();
    drop(scene);
    let path = dir.join(format!(
        "fiatlux-loader-{}-{triangles}.obj",
        std::process::id()
    ));
    let file_bytes = write_obj(&mesh, &path)?;
    drop(mesh);
    let before = reset_peak().then(|| proc_status("VmRSS:")).flatten();
    let t = Instant::now();
    let loaded = load_obj(&path);
    let load_ms = ms_since(t);
    let peak = proc_status("VmHWM:");
    let _ = std::fs::remove_file(&path);
    let model = loaded?;
    let scene_bytes: u64 = model.meshes.iter().map(|(m, _)| mesh_bytes(m)).sum();
    let peak_bytes = before.zip(peak).map(|(b, p)| p.saturating_sub(b));
    Ok(LoaderRecord {
        triangles: model.triangle_count() as u64,
        file_bytes,
        load_ms,
        mb_per_s: file_bytes as f64 / 1e6 / (load_ms / 1e3),
        scene_bytes,
        peak_bytes,
        peak_over_scene: peak_bytes.map(|p| p as f64 / scene_bytes.max(1) as f64),
    })
}

/// The loader records as a Markdown table.
pub fn loader_table(records: &[LoaderRecord]) -> String {
    let mut out = String::from(
        "| triangles | file MB | load ms | MB/s | meshes MB | peak MB | peak / meshes |\n\
         |---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let mb = |b: u64| b as f64 / 1e6;
    for r in records {
        out += &format!(
            "| {} | {:.1} | {:.0} | {:.1} | {:.1} | {} | {} |\n",
            r.triangles,
            mb(r.file_bytes),
            r.load_ms,
            r.mb_per_s,
            mb(r.scene_bytes),
            r.peak_bytes.map_or("-".into(), |p| format!("{:.1}", mb(p))),
            r.peak_over_scene.map_or("-".into(), |p| format!("{p:.2}")),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_file_loads_back_with_its_size_and_memory() {
        let dir = std::env::temp_dir();
        let r = measure(2_000, &dir).expect("loads");
        assert!(r.triangles > 1_000 && r.triangles < 4_000, "{r:?}");
        assert!(r.file_bytes > r.triangles * 20, "{r:?}");
        assert!(r.load_ms > 0.0 && r.mb_per_s > 0.0);
        assert_eq!(r.scene_bytes % 12, 0);
        assert!(loader_table(&[r]).lines().count() == 3);
    }
}
