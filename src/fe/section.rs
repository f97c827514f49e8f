//! The half cross-section of the deck: the specimen and the platen as structured blocks of
//! 8-node quadrilaterals, their `*NODE` and `*ELEMENT` lines, the contact surfaces and the node
//! sets of boundary conditions and output.

/// The structured node grid of one block of 8-node quadrilaterals: `(2 nx + 1) × (2 ny + 1)`
/// positions without the element centres, numbered row by row from `first`.
pub(super) struct Block {
    pub(super) first: usize,
    pub(super) nx: usize,
    pub(super) ny: usize,
    pub(super) origin: [f64; 2],
    pub(super) size: [f64; 2],
    /// Largest over smallest element size along x and y, the smallest at the far (+) end.
    pub(super) grading: [f64; 2],
}

/// Inner radius of the section over the specimen's radius. CalculiX's surface-to-surface
/// contact does not act on a slave face that touches the axis: with the section starting at
/// r = 0 the nodes of the first face sank into the platen (77 µm at μ = 0.2, 150 µs), unloaded.
/// Starting at r = R/200 with u_r = 0 there (a pin of 0.0025 % of the face's area) keeps the
/// whole face in contact; f_i changed by +0.12 % at μ = 0.2.
pub(super) const AXIS_GAP: f64 = 5e-3;

/// The fraction of a block's length at element boundary `k` of `n`, the element sizes
/// shrinking geometrically to `1 / grading` of the first at the far end.
fn graded(k: usize, n: usize, grading: f64) -> f64 {
    if n < 2 || grading == 1.0 {
        return k as f64 / n as f64;
    }
    let q = grading.powf(-1.0 / (n - 1) as f64);
    (1.0 - q.powi(k as i32)) / (1.0 - q.powi(n as i32))
}

impl Block {
    /// Whether grid position (i, j) holds a node (element centres do not).
    fn has(i: usize, j: usize) -> bool {
        !(i % 2 == 1 && j % 2 == 1)
    }

    /// The node number at grid position (i, j).
    pub(super) fn node(&self, i: usize, j: usize) -> usize {
        let full = 2 * self.nx + 1;
        // Rows below j: even rows hold `full` nodes, odd rows `nx + 1`.
        let below = (j / 2) * (full + self.nx + 1) + (j % 2) * full;
        let within = if j % 2 == 1 { i / 2 } else { i };
        self.first + below + within
    }

    /// The number after the block's last node.
    pub(super) fn end(&self) -> usize {
        self.node(2 * self.nx, 2 * self.ny) + 1
    }

    /// The coordinates of grid position (i, j): element corners graded, mid-side nodes
    /// halfway between them.
    pub(super) fn position(&self, i: usize, j: usize) -> [f64; 2] {
        let along = |d: usize, i: usize, n: usize| {
            let at = |k: usize| graded(k, n, self.grading[d]);
            let fraction =
                if i.is_multiple_of(2) { at(i / 2) } else { 0.5 * (at(i / 2) + at(i / 2 + 1)) };
            self.origin[d] + self.size[d] * fraction
        };
        [along(0, i, self.nx), along(1, j, self.ny)]
    }

    /// `*NODE` lines of the block.
    pub(super) fn node_lines(&self, out: &mut String) {
        for j in 0..=2 * self.ny {
            for i in (0..=2 * self.nx).filter(|&i| Self::has(i, j)) {
                let [x, y] = self.position(i, j);
                out.push_str(&format!("{},{x:.12e},{y:.12e}\n", self.node(i, j)));
            }
        }
    }

    /// The 8 nodes of element (ex, ey) in CalculiX order: corners counter-clockwise from the
    /// lower left, then the mid-sides bottom, right, top, left (faces S1 bottom, S2 right,
    /// S3 top, S4 left).
    fn element(&self, ex: usize, ey: usize) -> [usize; 8] {
        let (i, j) = (2 * ex, 2 * ey);
        let n = |a: usize, b: usize| self.node(i + a, j + b);
        [n(0, 0), n(2, 0), n(2, 2), n(0, 2), n(1, 0), n(2, 1), n(1, 2), n(0, 1)]
    }
}

/// Comma-separated lines of at most 8 numbers (CalculiX reads 16 per line for sets).
fn set_lines(out: &mut String, items: impl IntoIterator<Item = usize>) {
    let items: Vec<String> = items.into_iter().map(|n| n.to_string()).collect();
    for chunk in items.chunks(8) {
        out.push_str(&chunk.join(","));
        out.push('\n');
    }
}

/// The grid positions of the specimen's side (r = R) and top face (y = H/2), corner once.
pub(super) fn surface_nodes(specimen: &Block) -> Vec<(usize, usize)> {
    let side = (0..=2 * specimen.ny).map(|j| (2 * specimen.nx, j));
    let top = (0..2 * specimen.nx).map(|i| (i, 2 * specimen.ny));
    side.chain(top).collect()
}

/// `*ELEMENT` blocks; returns the specimen's top-row and outer-column elements.
pub(super) fn element_lines(
    out: &mut String,
    specimen: &Block,
    platen: &Block,
) -> (Vec<usize>, Vec<usize>) {
    let (mut top, mut side) = (Vec::new(), Vec::new());
    let mut number = 0;
    out.push_str("*ELEMENT,TYPE=CAX8R,ELSET=SPECIMEN\n");
    for ey in 0..specimen.ny {
        for ex in 0..specimen.nx {
            number += 1;
            push_element(out, number, &specimen.element(ex, ey));
            if ey + 1 == specimen.ny {
                top.push(number);
            }
            if ex + 1 == specimen.nx {
                side.push(number);
            }
        }
    }
    out.push_str("*ELEMENT,TYPE=CAX8R,ELSET=PLATENS\n");
    for ex in 0..platen.nx {
        number += 1;
        push_element(out, number, &platen.element(ex, 0));
    }
    (top, side)
}

/// One element line.
fn push_element(out: &mut String, number: usize, nodes: &[usize; 8]) {
    let nodes: Vec<String> = nodes.iter().map(|n| n.to_string()).collect();
    out.push_str(&format!("{number},{}\n", nodes.join(",")));
}

/// The contact surfaces and the node sets of boundary conditions and output.
pub(super) fn surfaces_and_sets(
    out: &mut String,
    specimen: &Block,
    platen: &Block,
    top: &[usize],
    side: &[usize],
) {
    out.push_str("*SURFACE,NAME=SLAVE,TYPE=ELEMENT\n");
    top.iter().for_each(|e| out.push_str(&format!("{e},S3\n")));
    side.iter().for_each(|e| out.push_str(&format!("{e},S2\n")));
    out.push_str("*SURFACE,NAME=MASTER,TYPE=ELEMENT\n");
    let first_platen = specimen.nx * specimen.ny + 1;
    (0..platen.nx).for_each(|k| out.push_str(&format!("{},S1\n", first_platen + k)));
    out.push_str("*NSET,NSET=AXIS\n");
    set_lines(out, (0..=2 * specimen.ny).map(|j| specimen.node(0, j)));
    out.push_str("*NSET,NSET=MIDPLANE\n");
    set_lines(out, (0..=2 * specimen.nx).map(|i| specimen.node(i, 0)));
    out.push_str("*NSET,NSET=PLATEN\n");
    set_lines(out, platen.first..platen.end());
    out.push_str("*NSET,NSET=SURFACE\n");
    set_lines(out, surface_nodes(specimen).into_iter().map(|(i, j)| specimen.node(i, j)));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_numbers_every_node_once_and_elements_close() {
        let b = Block {
            first: 1,
            nx: 3,
            ny: 2,
            origin: [0.0, 0.0],
            size: [1.0, 1.0],
            grading: [1.0; 2],
        };
        let mut seen = Vec::new();
        for j in 0..=4 {
            for i in (0..=6).filter(|&i| Block::has(i, j)) {
                seen.push(b.node(i, j));
            }
        }
        let expected: Vec<usize> = (1..b.end()).collect();
        assert_eq!(seen, expected);
        // Element (1, 1): its corner 3 is the corner 1 of element (2, 2)'s lower-left
        // neighbour pattern, i.e. position (4, 4).
        assert_eq!(b.element(1, 1)[2], b.node(4, 4));
        assert_eq!(b.element(0, 0)[4], b.node(1, 0));
    }

    #[test]
    fn graded_sizes_shrink_by_the_grading_and_fill_the_length() {
        let n = 5;
        let size = |k: usize| graded(k + 1, n, 4.0) - graded(k, n, 4.0);
        assert!((graded(n, n, 4.0) - 1.0).abs() < 1e-15);
        assert!((size(0) / size(n - 1) - 4.0).abs() < 1e-12);
        assert_eq!(graded(2, 4, 1.0), 0.5);
    }
}
