//! Coverage (method §6.4): the share of a square area's cells that hold at least one tree
//! vertex, the thesis's measure of how well a robot, with its gaits, can explore.

use serde::{Deserialize, Serialize};

/// A square area split into square cells. Default: 100 × 100 units in 5 × 5-unit cells (400).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoverageGrid {
    /// The area's lower corner (x, y), in units.
    pub origin: [f64; 2],
    /// The area's side, in units. Default 100.
    pub size: f64,
    /// Cells per side. Default 20 (5-unit cells).
    pub cells_per_side: usize,
}

impl CoverageGrid {
    /// The thesis's grid over `[origin, origin + 100]²`: 20 × 20 cells of 5 units.
    pub fn thesis(origin: [f64; 2]) -> CoverageGrid {
        CoverageGrid {
            origin,
            size: 100.0,
            cells_per_side: 20,
        }
    }

    /// The grid centred on `centre` (the CoSMO planner's: the area around the robot's start).
    pub fn centred(centre: [f64; 2]) -> CoverageGrid {
        CoverageGrid::thesis([centre[0] - 50.0, centre[1] - 50.0])
    }

    /// Side of a cell, in units.
    pub fn cell_size(&self) -> f64 {
        self.size / self.cells_per_side as f64
    }

    /// The cell (column, row) holding a point, or `None` outside the area. The area is closed
    /// on its far sides, so a point on the far edge counts in the last cell.
    pub fn cell_of(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let n = self.cells_per_side;
        let index = |v: f64, o: f64| {
            let u = (v - o) / self.cell_size();
            if !(u >= 0.0 && u <= n as f64) {
                return None;
            }
            Some((u as usize).min(n - 1))
        };
        Some((index(p[0], self.origin[0])?, index(p[1], self.origin[1])?))
    }

    /// Which cells hold at least one of `points` (row-major, `cells_per_side²` flags).
    pub fn visited(&self, points: impl IntoIterator<Item = [f64; 2]>) -> Vec<bool> {
        let n = self.cells_per_side;
        let mut cells = vec![false; n * n];
        for p in points {
            if let Some((c, r)) = self.cell_of(p) {
                cells[r * n + c] = true;
            }
        }
        cells
    }

    /// The percentage of cells visited by `points`.
    pub fn percent(&self, points: impl IntoIterator<Item = [f64; 2]>) -> f64 {
        let cells = self.visited(points);
        100.0 * cells.iter().filter(|&&v| v).count() as f64 / cells.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coverage_counts_cells_of_a_hand_made_tree() {
        let g = CoverageGrid::thesis([0.0, 0.0]);
        assert_eq!(g.cell_size(), 5.0);
        // Two vertices in one cell, one on a cell border (belongs to the upper cell), one on
        // the area's far corner, one outside.
        let points = [
            [1.0, 1.0],
            [4.9, 0.1],
            [5.0, 2.0],
            [100.0, 100.0],
            [-0.1, 50.0],
            [50.0, 101.0],
        ];
        let cells = g.visited(points);
        assert_eq!(cells.iter().filter(|&&v| v).count(), 3);
        assert!(cells[0] && cells[1] && cells[399]);
        assert_eq!(g.percent(points), 0.75);
        assert_eq!(g.percent([]), 0.0);
        let all = (0..20)
            .flat_map(|r| (0..20).map(move |c| [c as f64 * 5.0 + 2.5, r as f64 * 5.0 + 2.5]));
        assert_eq!(g.percent(all), 100.0);
        let centred = CoverageGrid::centred([0.0, 0.0]);
        assert_eq!(centred.cell_of([-50.0, -50.0]), Some((0, 0)));
        assert_eq!(centred.cell_of([0.0, 0.0]), Some((10, 10)));
        assert_eq!(centred.cell_of([f64::NAN, 0.0]), None);
    }
}
