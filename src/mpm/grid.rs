//! The regular background grid (CBG): trilinear cells of spacing (dx, dy, dz), unrestricted in
//! space, with optional mirror planes through the origin (a symmetric model's planes,
//! [`Grid::set_mirror`]) as its only boundary condition.
//!
//! Nodes sit on the lattice `x = (i dx, j dy, k dz)` anchored at the world origin. Each step the
//! active block of nodes is refitted to the box covering every CPDI corner, so the grid follows
//! the specimen wherever it goes; refitting never changes a result (nodes without mass do not
//! contribute). A corner leaving the allowed region (a runaway particle) is an error.

use nalgebra::Vector3;

/// The assembled grid vectors of one node (Table 3: M, p, F).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub struct Node {
    /// Lumped mass, kg.
    pub mass: f64,
    /// Momentum, kg m/s.
    pub momentum: Vector3<f64>,
    /// Force, N.
    pub force: Vector3<f64>,
}

/// The grid solution at one node (Table 3: `a^t = M⁻¹F`, `v^{t+1/2} = M⁻¹p + a^t Δt`); zero
/// at nodes without mass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub struct NodeMotion {
    /// Velocity `v^{t+1/2}`, m/s.
    pub velocity: Vector3<f64>,
    /// Acceleration `a^t`, m/s².
    pub acceleration: Vector3<f64>,
}

impl Node {
    fn add(&mut self, other: &Node) {
        self.mass += other.mass;
        self.momentum += other.momentum;
        self.force += other.force;
    }
}

/// The trilinear stencil of one point: 8 node indices and their weights `N̄_I(x)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stencil {
    /// Linear node indices.
    pub nodes: [usize; 8],
    /// Shape function values (they sum to 1).
    pub weights: [f64; 8],
}

/// Where a point sits in the fitted block: the cell's first node and the point's fractional
/// lattice coordinates in it, from which its [`Stencil`] follows ([`Grid::cell_stencil`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cell {
    /// Linear index of the cell's first (lowest) node.
    pub first: usize,
    /// Lattice coordinates of the cell's first node, relative to the block.
    pub base: [u32; 3],
    /// Fractional lattice coordinates in the cell, in [0, 1).
    pub frac: [f64; 3],
}

/// The nodes the stencils of a point's 8 domain corners share ([`Grid::merge_corners`]): a
/// block of 2 or 3 nodes along each axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerBlock {
    /// Linear index of the block's first (lowest) node.
    first: usize,
    /// Nodes along each axis, 2 or 3.
    extent: [usize; 3],
}

/// The sums per node of a [`CornerBlock`] of at most 3×3×3 nodes, node `(i, j, k)` of the
/// block at `(3i + j) 3 + k`.
pub type BlockSums = [[f64; 4]; 27];

/// Offsets in a 3×3×3 block (`(3i + j) 3 + k`) of a cell's 8 nodes from its first one, in
/// [`Stencil`] order.
const CELL_IN_BLOCK: [usize; 8] = [0, 1, 3, 4, 9, 10, 12, 13];

/// The active block of a regular lattice.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Spacing `[dx, dy, dz]`, m.
    pub spacing: Vector3<f64>,
    inv_spacing: Vector3<f64>,
    /// Lattice index of the block's first node.
    lo: [i64; 3],
    /// Nodes per axis in the block.
    dims: [usize; 3],
    /// Region no corner may leave: `[min, max]`, m.
    limits: [Vector3<f64>; 2],
    /// Axes whose plane through the origin is a mirror plane.
    mirror: [bool; 3],
    /// Assembled grid vectors, one per node of the block.
    pub nodes: Vec<Node>,
    /// Grid solution, one per node of the block (after [`Grid::compute_solution`]).
    pub motion: Vec<NodeMotion>,
}

/// A corner left the region the grid may cover.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a particle domain left the grid region (corner at [{x:e}, {y:e}, {z:e}] m)")]
pub struct OutsideGrid {
    /// x of the offending corner, m.
    pub x: f64,
    /// y of the offending corner, m.
    pub y: f64,
    /// z of the offending corner, m.
    pub z: f64,
}

impl Grid {
    /// A grid of `spacing` (m) that may cover the box `limits = [min, max]` (m).
    pub fn new(spacing: Vector3<f64>, limits: [Vector3<f64>; 2]) -> Grid {
        Grid {
            spacing,
            inv_spacing: spacing.map(|h| 1.0 / h),
            lo: [0; 3],
            dims: [0; 3],
            limits,
            mirror: [false; 3],
            nodes: Vec::new(),
            motion: Vec::new(),
        }
    }

    /// Make the planes x_d = 0 of the `axes` set mirror planes: the grid then holds the
    /// solution of the body together with its mirror images. [`Grid::compute_solution`] adds
    /// what the nodes beyond a plane received, mirrored, to their images, takes the normal
    /// momentum and force off the nodes on the plane (the mirror image's cancel them), and sets
    /// the nodes beyond the plane to the mirror images of theirs, so a point near the plane
    /// reads the whole body's field.
    pub fn set_mirror(&mut self, axes: [bool; 3]) {
        self.mirror = axes;
    }

    /// Nodes per axis of the active block.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Position of node `index`, m.
    pub fn node_position(&self, index: usize) -> Vector3<f64> {
        let lattice = self.lattice(index);
        Vector3::from_fn(|d, _| lattice[d] as f64 * self.spacing[d])
    }

    /// Refit the active block to cover the box `[min, max]` (and, with mirror planes, the
    /// images of the nodes beyond them) and zero all nodes.
    pub fn fit(&mut self, min: Vector3<f64>, max: Vector3<f64>) -> Result<(), OutsideGrid> {
        for p in [min, max] {
            let inside = (0..3).all(|d| p[d] >= self.limits[0][d] && p[d] <= self.limits[1][d]);
            if !inside {
                return Err(OutsideGrid { x: p.x, y: p.y, z: p.z });
            }
        }
        for d in 0..3 {
            let lo = (min[d] * self.inv_spacing[d]).floor() as i64;
            let hi = (max[d] * self.inv_spacing[d]).floor() as i64 + 1;
            // A node beyond a mirror plane needs its image in the block.
            let hi = if self.mirror[d] { hi.max(-lo) } else { hi };
            self.lo[d] = lo;
            self.dims[d] = (hi - lo + 1) as usize;
        }
        let n = self.dims.iter().product();
        self.nodes.clear();
        self.nodes.resize(n, Node::default());
        Ok(())
    }

    /// A zeroed node array the size of the active block (for a per-thread assembly buffer).
    pub fn reset_buffer(&self, buffer: &mut Vec<Node>) {
        buffer.clear();
        buffer.resize(self.nodes.len(), Node::default());
    }

    /// The trilinear stencil of point `x`, which must lie inside the fitted block.
    #[inline]
    pub fn stencil(&self, x: &Vector3<f64>) -> Stencil {
        self.cell_stencil(&self.cell(x))
    }

    /// The cell of point `x`, which must lie inside the fitted block.
    #[inline(always)]
    pub fn cell(&self, x: &Vector3<f64>) -> Cell {
        let mut base = [0usize; 3];
        let mut frac = [0.0; 3];
        for d in 0..3 {
            // Lattice coordinate relative to the block, >= 0 inside it, so truncation is the
            // floor (no libm call).
            let s = x[d] * self.inv_spacing[d] - self.lo[d] as f64;
            // (via i64: one conversion instruction, where f64 -> usize needs a branchy sequence)
            let c = s as i64;
            frac[d] = s - c as f64;
            base[d] = c as usize;
        }
        let [_, ny, nz] = self.dims;
        let first = (base[0] * ny + base[1]) * nz + base[2];
        Cell { first, base: base.map(|b| b as u32), frac }
    }

    /// The trilinear weights `N̄_I(x)` of a point in `cell` at its 8 nodes, in [`Stencil`]
    /// order.
    #[inline(always)]
    fn cell_weights(cell: &Cell) -> [f64; 8] {
        let w = cell.frac.map(|f| [1.0 - f, f]);
        std::array::from_fn(|n| w[0][n >> 2] * w[1][(n >> 1) & 1] * w[2][n & 1])
    }

    /// Merge the stencils of a point's 8 corners in `cells` with the corners' values `c`:
    /// add `Σ_a N̄_I(x_a) c_a` for every node `I` of the block of nodes holding all 8 stencils
    /// into `sums` (one sum per node, where the corners' stencils share nodes). `None` if the
    /// cells span more than two cells along an axis.
    #[inline(always)]
    pub fn merge_corners(
        &self,
        cells: &[Cell; 8],
        c: &[[f64; 4]; 8],
        sums: &mut BlockSums,
    ) -> Option<CornerBlock> {
        let mut start = [0u32; 3];
        let mut extent = [0usize; 3];
        for d in 0..3 {
            let (lo, hi) = cells
                .iter()
                .fold((u32::MAX, 0), |(lo, hi), cell| (lo.min(cell.base[d]), hi.max(cell.base[d])));
            if hi - lo > 1 {
                return None;
            }
            start[d] = lo;
            extent[d] = (hi - lo) as usize + 2;
        }
        for (cell, value) in cells.iter().zip(c) {
            let o = std::array::from_fn::<usize, 3, _>(|d| (cell.base[d] - start[d]) as usize & 1);
            let origin = (o[0] * 3 + o[1]) * 3 + o[2];
            let weights = Self::cell_weights(cell);
            for n in 0..8 {
                let sum = &mut sums[origin + CELL_IN_BLOCK[n]];
                for q in 0..4 {
                    sum[q] += value[q] * weights[n];
                }
            }
        }
        let [_, ny, nz] = self.dims;
        let [i, j, k] = start.map(|s| s as usize);
        Some(CornerBlock { first: (i * ny + j) * nz + k, extent })
    }

    /// Call `f` with the linear index of every node of `block` and its sum in `sums`.
    #[inline(always)]
    pub fn for_each_block_node(
        &self,
        block: &CornerBlock,
        sums: &BlockSums,
        mut f: impl FnMut(usize, &[f64; 4]),
    ) {
        let [_, ny, nz] = self.dims;
        for i in 0..block.extent[0] {
            for j in 0..block.extent[1] {
                let (row, local) = (block.first + (i * ny + j) * nz, (i * 3 + j) * 3);
                for k in 0..block.extent[2] {
                    f(row + k, &sums[local + k]);
                }
            }
        }
    }

    /// The trilinear stencil of a point in `cell` (of this fit of the block).
    #[inline(always)]
    pub fn cell_stencil(&self, cell: &Cell) -> Stencil {
        let [_, ny, nz] = self.dims;
        let nodes =
            std::array::from_fn(|n| cell.first + ((n >> 2) * ny + ((n >> 1) & 1)) * nz + (n & 1));
        Stencil { nodes, weights: Self::cell_weights(cell) }
    }

    /// Add the per-thread buffers into the nodes, in buffer order (deterministic).
    pub fn reduce(&mut self, buffers: &[Vec<Node>]) {
        use rayon::prelude::*;
        self.nodes.par_iter_mut().enumerate().for_each(|(i, node)| {
            for b in buffers {
                node.add(&b[i]);
            }
        });
    }

    /// Table 3, "compute grid solution" with the lumped mass: `a^t = F/M`,
    /// `v^{t+1/2} = p/M + a^t Δt` into [`Grid::motion`].
    pub fn compute_solution(&mut self, dt: f64) {
        use rayon::prelude::*;
        self.apply_mirror();
        self.motion.resize(self.nodes.len(), NodeMotion::default());
        self.motion.par_iter_mut().zip(&self.nodes).for_each(|(m, n)| {
            if n.mass <= 0.0 {
                *m = NodeMotion::default();
                return;
            }
            let a = n.force / n.mass;
            *m = NodeMotion { velocity: n.momentum / n.mass + a * dt, acceleration: a };
        });
    }

    /// The mirror planes' conditions on the assembled nodes (see [`Grid::set_mirror`]), in
    /// node order (deterministic).
    fn apply_mirror(&mut self) {
        if !self.mirror.contains(&true) {
            return;
        }
        for index in 0..self.nodes.len() {
            if let Some((image, flip)) = self.mirror_image(index) {
                let ghost = self.nodes[index];
                let node = &mut self.nodes[image];
                node.mass += ghost.mass;
                node.momentum += ghost.momentum.component_mul(&flip);
                node.force += ghost.force.component_mul(&flip);
            }
        }
        for index in 0..self.nodes.len() {
            let lattice = self.lattice(index);
            let node = &mut self.nodes[index];
            for d in (0..3).filter(|&d| self.mirror[d] && lattice[d] == 0) {
                node.momentum[d] = 0.0;
                node.force[d] = 0.0;
            }
        }
        for index in 0..self.nodes.len() {
            if let Some((image, flip)) = self.mirror_image(index) {
                let node = self.nodes[image];
                self.nodes[index] = Node {
                    mass: node.mass,
                    momentum: node.momentum.component_mul(&flip),
                    force: node.force.component_mul(&flip),
                };
            }
        }
    }

    /// Lattice coordinates of node `index` of the block.
    fn lattice(&self, index: usize) -> [i64; 3] {
        let [_, ny, nz] = self.dims;
        let ijk = [index / (ny * nz), (index / nz) % ny, index % nz];
        std::array::from_fn(|d| self.lo[d] + ijk[d] as i64)
    }

    /// For a node beyond a mirror plane ([`Grid::set_mirror`]): its image's index and the
    /// signs (±1 per axis) that mirror a vector onto it; `None` for a node on the body's side
    /// of every plane.
    pub fn mirror_image(&self, index: usize) -> Option<(usize, Vector3<f64>)> {
        let lattice = self.lattice(index);
        let beyond = |d: usize| self.mirror[d] && lattice[d] < 0;
        if !(0..3).any(beyond) {
            return None;
        }
        let flip = Vector3::from_fn(|d, _| if beyond(d) { -1.0 } else { 1.0 });
        let [_, ny, nz] = self.dims;
        let local = [0, 1, 2].map(|d| {
            let image = if beyond(d) { -lattice[d] } else { lattice[d] };
            (image - self.lo[d]) as usize
        });
        debug_assert!(
            (0..3).all(|d| local[d] < self.dims[d]),
            "image outside the block: fit after set_mirror"
        );
        Some(((local[0] * ny + local[1]) * nz + local[2], flip))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point's corners, `spread` wide about `centre` (m), on a grid of 0.4 mm cells.
    fn corners_about(centre: [f64; 3], spread: f64) -> (Grid, [Vector3<f64>; 8]) {
        let mut grid =
            Grid::new(Vector3::repeat(4e-4), [Vector3::repeat(-1e-2), Vector3::repeat(1e-2)]);
        let c = Vector3::from(centre);
        let corners: [Vector3<f64>; 8] = std::array::from_fn(|a| {
            // A sheared brick: the corners' cells differ along every axis for a wide spread.
            let s = Vector3::new(((a >> 2) & 1) as f64, ((a >> 1) & 1) as f64, (a & 1) as f64);
            c + Vector3::new(s.x + 0.3 * s.y, s.y - 0.2 * s.z, s.z + 0.1 * s.x) * spread
        });
        grid.fit(c - Vector3::repeat(3.0 * spread), c + Vector3::repeat(3.0 * spread))
            .expect("inside");
        (grid, corners)
    }

    #[test]
    fn merged_corner_stencils_reproduce_the_corners_weights_and_positions() {
        let cases = [
            ([1.1e-3, -0.1e-3, 1.9e-3], 1.8e-4, 27),
            ([-0.1e-3, 0.35e-3, 0.3e-3], 2e-4, 27),
            ([0.1e-3, 0.1e-3, 0.1e-3], 1e-4, 8),
        ];
        for (centre, spread, expected_nodes) in cases {
            let (grid, corners) = corners_about(centre, spread);
            let cells = corners.map(|x| grid.cell(&x));
            let values: [[f64; 4]; 8] =
                std::array::from_fn(|a| [0.1 + 0.01 * a as f64, a as f64, -2.0, 0.5 * a as f64]);
            let mut sums = [[0.0; 4]; 27];
            let block = grid.merge_corners(&cells, &values, &mut sums).expect("2 cells per axis");
            // Trilinear shape functions sum to 1 and reproduce linear fields exactly: Σ_I W_I
            // = Σ_a c_a and Σ_I W_I x_I = Σ_a c_a x_a for each value c, to round-off (at most
            // 2.6e-16 of the sums' scale measured, so 3e-15).
            let mut total = [0.0; 4];
            let mut moment = [Vector3::zeros(); 4];
            let mut nodes = 0;
            grid.for_each_block_node(&block, &sums, |index, sum| {
                nodes += 1;
                for q in 0..4 {
                    total[q] += sum[q];
                    moment[q] += grid.node_position(index) * sum[q];
                }
            });
            for q in 0..4 {
                let want: f64 = values.iter().map(|v| v[q]).sum();
                let scale: f64 = values.iter().map(|v| v[q].abs()).sum();
                assert!((total[q] - want).abs() <= 3e-15 * scale, "{q}: {total:?}");
                let at: Vector3<f64> = (0..8).map(|a| corners[a] * values[a][q]).sum();
                let err = (moment[q] - at).norm();
                assert!(err <= 3e-15 * scale * (corners[0].norm() + spread), "{q}: {err:e}");
            }
            // 3 nodes along an axis where the corners straddle a cell boundary, else 2.
            assert_eq!(nodes, expected_nodes, "{centre:?}");
        }
        // Corners over three cells along an axis do not merge.
        let (grid, corners) = corners_about([1.1e-3, -0.3e-3, 2.05e-3], 5e-4);
        let mut sums = [[0.0; 4]; 27];
        assert!(grid
            .merge_corners(&corners.map(|x| grid.cell(&x)), &[[1.0; 4]; 8], &mut sums)
            .is_none());
    }

    #[test]
    fn mirror_planes_add_the_images_of_the_whole_body_to_the_nodes_and_mirror_them_back() {
        // Unit spacing, mirror planes x = 0 and z = 0, the block over lattice -1..2 per axis.
        let mut grid =
            Grid::new(Vector3::repeat(1.0), [Vector3::repeat(-9.0), Vector3::repeat(9.0)]);
        grid.set_mirror([true, false, true]);
        grid.fit(Vector3::new(-0.5, 0.0, -0.5), Vector3::new(1.5, 1.0, 1.5)).expect("inside");
        let at = |l: [f64; 3]| {
            let x = Vector3::from(l);
            (0..grid.nodes.len()).find(|&i| grid.node_position(i) == x).expect("node in block")
        };
        let node = |m: f64, p: [f64; 3], f: [f64; 3]| Node {
            mass: m,
            momentum: Vector3::from(p),
            force: Vector3::from(f),
        };
        let (ghost, image) = (at([-1.0, 0.0, -1.0]), at([1.0, 0.0, 1.0]));
        let (plane_ghost, plane) = (at([0.0, 0.0, -1.0]), at([0.0, 0.0, 1.0]));
        grid.nodes[ghost] = node(1.0, [1.0, 2.0, 3.0], [4.0, 5.0, 6.0]);
        grid.nodes[image] = node(2.0, [10.0, 20.0, 30.0], [40.0, 50.0, 60.0]);
        grid.nodes[plane_ghost] = node(0.5, [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]);
        grid.nodes[plane] = node(3.0, [7.0, 8.0, 9.0], [1.0, 1.0, 1.0]);
        grid.compute_solution(0.1);
        // The whole body's sums by hand: the image gains the ghost's values mirrored in x and
        // z; the node on x = 0 gains its z-image's and loses its x-components (its x-mirror
        // image's cancel them); the nodes beyond the planes are their images mirrored.
        let expected = [
            (image, node(3.0, [9.0, 22.0, 27.0], [36.0, 55.0, 54.0])),
            (ghost, node(3.0, [-9.0, 22.0, -27.0], [-36.0, 55.0, -54.0])),
            (plane, node(3.5, [0.0, 9.0, 8.0], [0.0, 3.0, -1.0])),
            (plane_ghost, node(3.5, [0.0, 9.0, -8.0], [0.0, 3.0, 1.0])),
        ];
        for (i, want) in expected {
            assert_eq!(grid.nodes[i], want, "node at {}", grid.node_position(i));
            let a = want.force / want.mass;
            assert_eq!(grid.motion[i].acceleration, a);
            assert_eq!(grid.motion[i].velocity, want.momentum / want.mass + a * 0.1);
        }
    }
}
