//! VTK XML unstructured-grid (`.vtu`, ASCII) snapshots of particles and cracks, for ParaView.
//! Functions return the document as a `String`; the caller writes it.

use std::fmt::Write as _;

use super::cracks::CrackEvent;
use super::particles::Particles;

fn header(out: &mut String, n: usize) {
    out.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n");
    let _ = writeln!(out, "<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">");
}

fn points(out: &mut String, pts: impl Iterator<Item = [f64; 3]>) {
    out.push_str(
        "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for p in pts {
        let _ = writeln!(out, "{} {} {}", p[0], p[1], p[2]);
    }
    out.push_str("</DataArray>\n</Points>\n");
}

fn vertex_cells(out: &mut String, n: usize) {
    out.push_str("<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for k in 0..n {
        let _ = writeln!(out, "{k}");
    }
    out.push_str("</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for k in 0..n {
        let _ = writeln!(out, "{}", k + 1);
    }
    out.push_str("</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in 0..n {
        out.push_str("1\n");
    }
    out.push_str("</DataArray>\n</Cells>\n");
}

fn scalar(out: &mut String, name: &str, ty: &str, vals: impl Iterator<Item = String>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
    );
    for v in vals {
        out.push_str(&v);
        out.push('\n');
    }
    out.push_str("</DataArray>\n");
}

fn footer(out: &mut String) {
    out.push_str("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
}

/// Particles as points with `radius_m`, `group`, `velocity_m_s` (3) and `force_n` (3).
pub fn particles_vtu(p: &Particles) -> String {
    let n = p.len();
    let mut out = String::with_capacity(n * 120);
    header(&mut out, n);
    points(&mut out, p.pos.iter().copied());
    vertex_cells(&mut out, n);
    out.push_str("<PointData Scalars=\"radius_m\">\n");
    scalar(
        &mut out,
        "radius_m",
        "Float64",
        p.radius.iter().map(|r| r.to_string()),
    );
    scalar(
        &mut out,
        "group",
        "Int32",
        p.group.iter().map(|g| g.to_string()),
    );
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"velocity_m_s\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for v in &p.vel {
        let _ = writeln!(out, "{} {} {}", v[0], v[1], v[2]);
    }
    out.push_str("</DataArray>\n");
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"force_n\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for v in &p.force {
        let _ = writeln!(out, "{} {} {}", v[0], v[1], v[2]);
    }
    out.push_str("</DataArray>\n</PointData>\n");
    footer(&mut out);
    out
}

/// Cracks as points at their contact points with `kind` (1 tensile, 2 shear), `size_m`, `step`
/// and `normal` (3).
pub fn cracks_vtu(cracks: &[CrackEvent]) -> String {
    let n = cracks.len();
    let mut out = String::with_capacity(n * 120 + 512);
    header(&mut out, n);
    points(&mut out, cracks.iter().map(|c| [c.x_m, c.y_m, c.z_m]));
    vertex_cells(&mut out, n);
    out.push_str("<PointData Scalars=\"kind\">\n");
    scalar(
        &mut out,
        "kind",
        "Int32",
        cracks.iter().map(|c| c.kind.yade_code().to_string()),
    );
    scalar(
        &mut out,
        "size_m",
        "Float64",
        cracks.iter().map(|c| c.size_m.to_string()),
    );
    scalar(
        &mut out,
        "step",
        "Int64",
        cracks.iter().map(|c| c.step.to_string()),
    );
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"normal\" NumberOfComponents=\"3\" format=\"ascii\">"
    );
    for c in cracks {
        let _ = writeln!(out, "{} {} {}", c.nx, c.ny, c.nz);
    }
    out.push_str("</DataArray>\n</PointData>\n");
    footer(&mut out);
    out
}
