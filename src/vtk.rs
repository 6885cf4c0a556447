//! VTK output that ParaView opens: legacy ASCII polydata files, one for the
//! particles (points with radius, temperature, displacement, force sums) and
//! one for the contacts (lines between centres with force and heat).
//! Use the "Glyph" filter with scale by `radius` to draw spheres.

use crate::assembly::ContactKind;
use crate::bed::Bed;
use std::fmt::Write as _;
use std::path::Path;

fn pad3<const D: usize>(v: &crate::system::Vector<D>) -> [f64; 3] {
    let mut o = [0.0; 3];
    for c in 0..D.min(3) {
        o[c] = v[c];
    }
    o
}

/// Writes `particles.vtk` and `contacts.vtk` (suffixed by `tag`) into `dir`.
pub fn write<const D: usize>(bed: &Bed<D>, dir: &Path, tag: &str) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let n = bed.n_particles();
    let pos = bed.positions();
    let radii = bed.radii();
    let recs = bed.contacts();
    let mut fsum = vec![0.0f64; n];
    let mut fvec = vec![[0.0f64; 3]; n];
    for r in &recs {
        if r.force_n <= 0.0 {
            continue;
        }
        match r.kind {
            ContactKind::Pair { m, n: k } => {
                fsum[m] += r.force_n;
                fsum[k] += r.force_n;
                let d = pos[k] - pos[m];
                let u = pad3(&(d / d.norm()));
                for c in 0..3 {
                    fvec[k][c] += u[c] * r.force_n;
                    fvec[m][c] -= u[c] * r.force_n;
                }
            }
            ContactKind::Wall { wall, particle } => {
                fsum[particle] += r.force_n;
                let u = pad3(&bed.system.walls[wall].normal);
                for c in 0..3 {
                    fvec[particle][c] += u[c] * r.force_n;
                }
            }
        }
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# vtk DataFile Version 3.0\nhotpress bed particles\nASCII\nDATASET POLYDATA\nPOINTS {n} double"
    );
    for x in &pos {
        let p = pad3(x);
        let _ = writeln!(s, "{:.17e} {:.17e} {:.17e}", p[0], p[1], p[2]);
    }
    let _ = writeln!(s, "VERTICES {n} {}", 2 * n);
    for i in 0..n {
        let _ = writeln!(s, "1 {i}");
    }
    let _ = writeln!(s, "POINT_DATA {n}");
    let scalar = |s: &mut String, name: &str, v: &mut dyn Iterator<Item = f64>| {
        let _ = writeln!(s, "SCALARS {name} double 1\nLOOKUP_TABLE default");
        for x in v {
            let _ = writeln!(s, "{x:.10e}");
        }
    };
    scalar(&mut s, "radius", &mut radii.iter().copied());
    scalar(&mut s, "temperature", &mut bed.state.temperatures_k.iter().copied());
    scalar(&mut s, "force_sum", &mut fsum.iter().copied());
    scalar(&mut s, "rattler", &mut bed.rattler.iter().map(|&r| r as u8 as f64));
    let _ = writeln!(s, "VECTORS displacement double");
    for u in &bed.state.geometry.displacement {
        let p = pad3(u);
        let _ = writeln!(s, "{:.10e} {:.10e} {:.10e}", p[0], p[1], p[2]);
    }
    let _ = writeln!(s, "VECTORS net_force double");
    for f in &fvec {
        let _ = writeln!(s, "{:.10e} {:.10e} {:.10e}", f[0], f[1], f[2]);
    }
    crate::atomic_write::write(&dir.join(format!("particles{tag}.vtk")), s.as_bytes())?;

    let lines: Vec<(usize, usize, f64, f64)> = recs
        .iter()
        .filter(|r| r.force_n > 0.0)
        .filter_map(|r| match r.kind {
            ContactKind::Pair { m, n } => Some((m, n, r.force_n, r.heat_w)),
            _ => None,
        })
        .collect();
    let mut c = String::new();
    let _ = writeln!(
        c,
        "# vtk DataFile Version 3.0\nhotpress bed contacts\nASCII\nDATASET POLYDATA\nPOINTS {n} double"
    );
    for x in &pos {
        let p = pad3(x);
        let _ = writeln!(c, "{:.17e} {:.17e} {:.17e}", p[0], p[1], p[2]);
    }
    let _ = writeln!(c, "LINES {} {}", lines.len(), 3 * lines.len());
    for (m, k, _, _) in &lines {
        let _ = writeln!(c, "2 {m} {k}");
    }
    let _ = writeln!(c, "CELL_DATA {}", lines.len());
    let _ = writeln!(c, "SCALARS force double 1\nLOOKUP_TABLE default");
    for l in &lines {
        let _ = writeln!(c, "{:.10e}", l.2);
    }
    let _ = writeln!(c, "SCALARS heat double 1\nLOOKUP_TABLE default");
    for l in &lines {
        let _ = writeln!(c, "{:.10e}", l.3);
    }
    crate::atomic_write::write(&dir.join(format!("contacts{tag}.vtk")), c.as_bytes())
}
