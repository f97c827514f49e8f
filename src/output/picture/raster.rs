//! The raster behind a picture: cells cut by a plane (six tetrahedra per hexahedron) or seen
//! from +z, filled into an RGB image with a depth buffer, and the outlines of the cells.

use super::Cells;

/// The map from picture coordinates (mm) to raster pixels.
#[derive(Clone, Copy, Debug)]
pub(super) struct Frame {
    /// x at the left edge, mm.
    pub(super) x0: f64,
    /// y at the top edge, mm.
    pub(super) y1: f64,
    /// Pixels per mm.
    pub(super) scale: f64,
}

impl Frame {
    pub(super) fn pixel(&self, p: [f64; 3]) -> [f64; 3] {
        [(p[0] - self.x0) * self.scale, (self.y1 - p[1]) * self.scale, p[2]]
    }
}

/// An RGB raster with a depth buffer and the cell drawn at each pixel.
pub(super) struct Raster {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) frame: Frame,
    pub(super) rgb: Vec<u8>,
    pub(super) depth: Vec<f64>,
    pub(super) cell: Vec<u32>,
}

/// A pixel no cell covers.
pub(super) const EMPTY: u32 = u32::MAX;

/// The six tetrahedra of a hexahedron around its diagonal 0–6 (VTK corner order).
pub(super) const TETS: [[usize; 4]; 6] =
    [[0, 1, 2, 6], [0, 2, 3, 6], [0, 3, 7, 6], [0, 7, 4, 6], [0, 4, 5, 6], [0, 5, 1, 6]];
/// The six faces of a hexahedron (VTK corner order).
pub(super) const FACES: [[usize; 4]; 6] =
    [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
/// The six edges of a tetrahedron.
pub(super) const TET_EDGES: [[usize; 2]; 6] = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]];

impl Raster {
    pub(super) fn new(width: u32, height: u32, frame: Frame) -> Raster {
        let n = (width * height) as usize;
        Raster {
            width,
            height,
            frame,
            rgb: vec![255; 3 * n],
            depth: vec![f64::NEG_INFINITY; n],
            cell: vec![EMPTY; n],
        }
    }

    /// Fill every cell's cut by the plane z = `z` (mm), each cell cut at least a quarter of its
    /// thickness inside it (see [`cell_cut_height`]); where two cells overlap, the higher cut
    /// is in front.
    pub(super) fn section(&mut self, cells: Cells, colours: &[[u8; 3]], z: f64) {
        for (c, cell) in cells.cells.iter().enumerate() {
            let corner = |a: usize| cells.points[cell[a]];
            let Some(z) = cell_cut_height(&cell.map(|i| cells.points[i][2]), z) else { continue };
            for tet in TETS {
                let v = tet.map(corner);
                let cut = tet_cut(&v, z);
                for k in 1..cut.len().saturating_sub(1) {
                    let tri = [cut[0], cut[k], cut[k + 1]].map(|p| self.frame.pixel(p));
                    self.triangle(tri, colours[c], c as u32);
                }
            }
        }
    }

    /// Fill every cell's faces, the face nearest to +z in front.
    pub(super) fn surface(&mut self, cells: Cells, colours: &[[u8; 3]]) {
        for (c, cell) in cells.cells.iter().enumerate() {
            for face in FACES {
                let q = face.map(|a| self.frame.pixel(cells.points[cell[a]]));
                self.triangle([q[0], q[1], q[2]], colours[c], c as u32);
                self.triangle([q[0], q[2], q[3]], colours[c], c as u32);
            }
        }
    }

    /// Darken (to 60 %) every covered pixel whose right or lower neighbour shows another cell
    /// or nothing: the visible outlines of the cells.
    pub(super) fn darken_outlines(&mut self) {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut edge = vec![false; w * h];
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                if self.cell[i] == EMPTY {
                    continue;
                }
                let right = (x + 1 < w).then(|| self.cell[i + 1]);
                let below = (y + 1 < h).then(|| self.cell[i + w]);
                edge[i] = [right, below].iter().flatten().any(|&n| n != self.cell[i]);
            }
        }
        for (i, _) in edge.iter().enumerate().filter(|(_, e)| **e) {
            for c in &mut self.rgb[3 * i..3 * i + 3] {
                *c = (*c as f64 * 0.6) as u8;
            }
        }
    }

    /// Fill the triangle `p` (pixel x, pixel y, depth) where it is nearer than what is drawn:
    /// pixel centres inside it (edges included) take `colour`.
    pub(super) fn triangle(&mut self, p: [[f64; 3]; 3], colour: [u8; 3], cell: u32) {
        let area = edge_function(p[0], p[1], p[2]);
        if !area.is_finite() || area.abs() < 1e-12 {
            return;
        }
        let lo = |d: usize| p.iter().map(|q| q[d]).fold(f64::INFINITY, f64::min);
        let hi = |d: usize| p.iter().map(|q| q[d]).fold(f64::NEG_INFINITY, f64::max);
        let x0 = (lo(0) - 0.5).ceil().max(0.0) as usize;
        let y0 = (lo(1) - 0.5).ceil().max(0.0) as usize;
        let x1 = ((hi(0) - 0.5).floor() as i64).min(self.width as i64 - 1);
        let y1 = ((hi(1) - 0.5).floor() as i64).min(self.height as i64 - 1);
        for y in y0 as i64..=y1 {
            for x in x0 as i64..=x1 {
                let q = [x as f64 + 0.5, y as f64 + 0.5, 0.0];
                let w = [
                    edge_function(p[1], p[2], q) / area,
                    edge_function(p[2], p[0], q) / area,
                    edge_function(p[0], p[1], q) / area,
                ];
                if w.iter().any(|&b| b < -1e-9) {
                    continue;
                }
                let depth = w[0] * p[0][2] + w[1] * p[1][2] + w[2] * p[2][2];
                let i = y as usize * self.width as usize + x as usize;
                if depth >= self.depth[i] {
                    self.depth[i] = depth;
                    self.cell[i] = cell;
                    self.rgb[3 * i..3 * i + 3].copy_from_slice(&colour);
                }
            }
        }
    }
}

/// Share of a cell's thickness (its corners' z range) that a section keeps off its faces.
pub(super) const SECTION_INSET: f64 = 0.25;

/// Where the plane z = `z` cuts a cell whose corners lie at heights `corner_z` (mm): `None`
/// if the plane misses it by more than [`SECTION_INSET`] of its thickness, else `z` moved at
/// least that share inside the cell. A plane through cell faces — z = 0 through the axis of a
/// mesh symmetric about it — would otherwise graze the faces, where the corners of
/// neighbouring material point domains scatter to both sides, and leave holes; this way both
/// layers next to it are cut through their full cross-section.
pub(super) fn cell_cut_height(corner_z: &[f64; 8], z: f64) -> Option<f64> {
    let lo = corner_z.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = corner_z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let inset = SECTION_INSET * (hi - lo);
    let spans = hi > lo; // false for a flat cell and for non-finite corners
    if !spans || z < lo - inset || z > hi + inset {
        return None;
    }
    Some(z.clamp(lo + inset, hi - inset))
}

/// Twice the signed area of the triangle (a, b, c) in the x–y plane.
pub(super) fn edge_function(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// The cut of the tetrahedron `v` by the plane z = `z`: 0, 3 or 4 points, ordered around
/// their centroid (a vertex on the plane counts as above it).
pub(super) fn tet_cut(v: &[[f64; 3]; 4], z: f64) -> Vec<[f64; 3]> {
    let d = v.map(|p| p[2] - z);
    let mut cut: Vec<[f64; 3]> = TET_EDGES
        .iter()
        .filter(|[a, b]| (d[*a] >= 0.0) != (d[*b] >= 0.0))
        .map(|&[a, b]| {
            let t = d[a] / (d[a] - d[b]);
            std::array::from_fn(|k| v[a][k] + t * (v[b][k] - v[a][k]))
        })
        .collect();
    let n = cut.len() as f64;
    let (cx, cy) = cut.iter().fold((0.0, 0.0), |(x, y), p| (x + p[0] / n, y + p[1] / n));
    cut.sort_by(|p, q| {
        let angle = |p: &[f64; 3]| (p[1] - cy).atan2(p[0] - cx);
        angle(p).total_cmp(&angle(q))
    });
    cut
}
