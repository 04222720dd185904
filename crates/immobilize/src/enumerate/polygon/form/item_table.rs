//! The circuit bit tables: every pair and triple of force directions of a part decided
//! once, so that the last feature of a candidate is decided by a few table reads.

use crate::enumerate::polygon::combination::{Item, NormalTable, CROSS_POS, NONPARALLEL};
use crate::kernel::Sign;
use crate::part::Polygon;
use crate::search::angular::AngularIndex;

/// Every pair and triple of force directions of a part, decided once: the circuit bits
/// of [`super::combination`] in rows, so that the last edge of a candidate is decided
/// by a few table reads against its prefix. Item ids: the edge at angular position `p`
/// is `p` (so a range of the angular order is a contiguous slice of every row); the two
/// normals of concave vertex `cv[c]` are `n + 2c` and `n + 2c + 1`.
pub struct ItemTable {
    size: usize,
    /// By unordered pair `x < y` (triangular index) and then by `z`.
    rows: Vec<u8>,
    /// By `x * size + y`.
    pairs: Vec<u8>,
}

impl ItemTable {
    /// Largest item count the table is built for (its rows take `size^3 / 2` bytes:
    /// 255 MB at 800).
    pub const MAX_ITEMS: usize = 800;
    /// Largest item count for rectilinear parts: their walks cut well without the tables
    /// (four normal directions), so beyond this the cubic build costs more than it saves.
    pub const MAX_ITEMS_RECTILINEAR: usize = 450;

    /// Whether the table is built for a part with `size` items.
    pub fn worth_building(part: &Polygon, size: usize) -> bool {
        size <= if part.is_rectilinear() { Self::MAX_ITEMS_RECTILINEAR } else { Self::MAX_ITEMS }
    }

    pub fn new(part: &Polygon, table: &NormalTable<'_>, idx: &AngularIndex) -> Option<ItemTable> {
        use rayon::prelude::*;
        let n = part.len();
        let cv = &idx.cv;
        let size = n + 2 * cv.len();
        if !Self::worth_building(part, size) {
            return None;
        }
        let item = |x: usize| {
            if x < n {
                Item::Edge(idx.order[x])
            } else {
                Item::Vertex(cv[(x - n) / 2], ((x - n) % 2) as u8)
            }
        };
        let pairs: Vec<u8> = (0..size * size)
            .into_par_iter()
            .map(|p| {
                let (x, y) = (p / size, p % size);
                if x == y {
                    0
                } else {
                    table.item_pair(item(x), item(y))
                }
            })
            .collect();
        // The sign of n_x x n_y from the pair bits: a triple is a circuit when its three
        // cyclic cross products have one nonzero sign; only circuits need determinants.
        let cross = |x: usize, y: usize| -> Sign {
            let p = pairs[x * size + y];
            if p & NONPARALLEL == 0 {
                Sign::Zero
            } else if p & CROSS_POS != 0 {
                Sign::Positive
            } else {
                Sign::Negative
            }
        };
        let mut rows = vec![0u8; size * (size - 1) / 2 * size];
        rows.par_chunks_mut(size).enumerate().for_each(|(r, row)| {
            let (x, y) = Self::unpair(size, r);
            let sxy = cross(x, y);
            if sxy == Sign::Zero {
                return;
            }
            for (z, b) in row.iter_mut().enumerate() {
                if z != x && z != y && cross(y, z) == sxy && cross(z, x) == sxy {
                    *b = table.item_circuit(item(x), item(y), item(z), sxy);
                }
            }
        });
        Some(ItemTable { size, rows, pairs })
    }

    fn pair_index(size: usize, x: usize, y: usize) -> usize {
        let (x, y) = if x < y { (x, y) } else { (y, x) };
        x * (2 * size - x - 1) / 2 + (y - x - 1)
    }

    fn unpair(size: usize, r: usize) -> (usize, usize) {
        let mut x = 0;
        let mut start = 0;
        while start + (size - x - 1) <= r {
            start += size - x - 1;
            x += 1;
        }
        (x, x + 1 + (r - start))
    }

    pub(crate) fn row(&self, x: usize, y: usize) -> &[u8] {
        let r = Self::pair_index(self.size, x, y);
        &self.rows[r * self.size..(r + 1) * self.size]
    }

    pub(crate) fn pair_row(&self, x: usize) -> &[u8] {
        &self.pairs[x * self.size..(x + 1) * self.size]
    }
}
