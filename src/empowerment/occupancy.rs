//! Ego-centric occupancy maps: the human's state z in the paper (c x r cells x 3 channels).

use serde::{Deserialize, Serialize};

use crate::walls::Walls;

/// Which axes the map uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MapFrame {
    /// x east, y north, as the world.
    World,
    /// x along the human's heading (its velocity direction; the last one kept while it stands).
    Heading,
}

/// The grid around each human.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OccupancyMapConfig {
    /// Cells along x (columns), 1..=32. More cells see farther or finer, at a larger network input.
    pub cells_x: usize,
    /// Cells along y (rows), 1..=32.
    pub cells_y: usize,
    /// Side of a cell (m), (0, 10].
    pub cell_size: f64,
    pub frame: MapFrame,
    /// Whether the robot appears in the humans' maps (it is physically there, visible or not).
    pub include_robot: bool,
    /// A fourth, static channel: 1 in each cell a wall passes through (or a solid fills). Off,
    /// the map is the paper's three channels, and a config without it reads and writes as before.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub walls: bool,
}

impl Default for OccupancyMapConfig {
    fn default() -> Self {
        Self {
            cells_x: 4,
            cells_y: 4,
            cell_size: 1.0,
            frame: MapFrame::World,
            include_robot: true,
            walls: false,
        }
    }
}

impl OccupancyMapConfig {
    /// Cells in the grid.
    pub fn cells(&self) -> usize {
        self.cells_x * self.cells_y
    }

    /// Channels: occupancy, vx, vy, and the walls where they are on.
    pub fn channels(&self) -> usize {
        3 + usize::from(self.walls)
    }

    /// Numbers per map: every channel for every cell.
    pub fn len(&self) -> usize {
        self.channels() * self.cells()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell (row-major: row * cells_x + column) holding a point at `offset` from the centre, in
    /// the map's frame; `None` outside the grid. Cell k spans [k, k + 1) cell sizes from the grid's
    /// lower-left corner, so a point on an inner border belongs to the cell above / to the right,
    /// and one on the upper or right outer border is outside.
    pub fn cell_of(&self, offset: [f64; 2]) -> Option<usize> {
        let half_x = self.cells_x as f64 * self.cell_size / 2.0;
        let half_y = self.cells_y as f64 * self.cell_size / 2.0;
        let col = ((offset[0] + half_x) / self.cell_size).floor();
        let row = ((offset[1] + half_y) / self.cell_size).floor();
        let inside = col >= 0.0 && row >= 0.0 && col < self.cells_x as f64 && row < self.cells_y as f64;
        inside.then(|| row as usize * self.cells_x + col as usize)
    }
}

/// `maps` (one after another, shaped as `from`) shaped as `to`: as they are where the shapes
/// agree, each map's first three channels where `from` is `to`'s grid with the walls channel
/// added (it comes last), and none where the grids differ. So an estimator without the walls
/// channel (the stochastic one) can score a world whose maps have it.
pub fn maps_as<'a>(
    maps: &'a [f32],
    from: &OccupancyMapConfig,
    to: &OccupancyMapConfig,
) -> Option<std::borrow::Cow<'a, [f32]>> {
    let grid = |m: &OccupancyMapConfig| (m.cells_x, m.cells_y, m.cell_size.to_bits(), m.frame);
    if from.len() == to.len() {
        return Some(std::borrow::Cow::Borrowed(maps));
    }
    (grid(from) == grid(to) && from.walls && !to.walls)
        .then(|| maps.chunks(from.len()).flat_map(|z| &z[..to.len()]).copied().collect::<Vec<f32>>().into())
}

/// Rotates `v` into a frame whose x axis points along `heading` (radians).
pub fn into_frame(v: [f64; 2], heading: f64) -> [f64; 2] {
    let (s, c) = heading.sin_cos();
    [c * v[0] + s * v[1], -s * v[0] + c * v[1]]
}

/// One human's map: for each other agent (position, velocity) whose centre falls in a cell, that
/// cell's occupancy is 1 and its velocity the mean of those agents' velocities (in the map's
/// frame). Channel-major: all occupancies, then all vx, then all vy, then (with `config.walls`)
/// 1 where `walls` pass through the cell. `heading` is used only in the heading frame.
pub fn occupancy_map(
    config: &OccupancyMapConfig,
    center: [f64; 2],
    heading: f64,
    others: impl IntoIterator<Item = ([f64; 2], [f64; 2])>,
    walls: &Walls,
    out: &mut Vec<f32>,
) {
    let cells = config.cells();
    out.clear();
    out.resize(config.len(), 0.0);
    if config.walls && !walls.is_empty() {
        static_channel(config, center, heading, walls, &mut out[3 * cells..]);
    }
    let mut counts = [0u16; 1024];
    let mut sums = vec![[0.0f64; 2]; cells];
    for (position, velocity) in others {
        let mut offset = [position[0] - center[0], position[1] - center[1]];
        let mut v = velocity;
        if config.frame == MapFrame::Heading {
            offset = into_frame(offset, heading);
            v = into_frame(v, heading);
        }
        if let Some(cell) = config.cell_of(offset) {
            counts[cell] += 1;
            sums[cell][0] += v[0];
            sums[cell][1] += v[1];
        }
    }
    for cell in 0..cells {
        if counts[cell] > 0 {
            let n = f64::from(counts[cell]);
            out[cell] = 1.0;
            out[cells + cell] = (sums[cell][0] / n) as f32;
            out[2 * cells + cell] = (sums[cell][1] / n) as f32;
        }
    }
}

/// The walls channel: each cell's square, placed in the world (turned with the map in the heading
/// frame), tested against the walls.
fn static_channel(
    config: &OccupancyMapConfig,
    center: [f64; 2],
    heading: f64,
    walls: &Walls,
    out: &mut [f32],
) {
    let angle = if config.frame == MapFrame::Heading { heading } else { 0.0 };
    let half = config.cell_size / 2.0;
    let corner = [-(config.cells_x as f64) * half, -(config.cells_y as f64) * half];
    for (cell, value) in out.iter_mut().enumerate() {
        let (row, col) = (cell / config.cells_x, cell % config.cells_x);
        let local = [corner[0] + (2 * col + 1) as f64 * half, corner[1] + (2 * row + 1) as f64 * half];
        // Back from the map's frame to the world's: the inverse of into_frame.
        let offset = into_frame(local, -angle);
        let at = parry2d_f64::math::Vector::new(center[0] + offset[0], center[1] + offset[1]);
        if walls.in_square(at, half, angle) {
            *value = 1.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(config: &OccupancyMapConfig, others: &[([f64; 2], [f64; 2])]) -> Vec<f32> {
        let mut out = Vec::new();
        occupancy_map(config, [10.0, 20.0], 0.0, others.iter().copied(), &Walls::default(), &mut out);
        out
    }

    #[test]
    fn a_hand_placed_layout_gives_the_exact_48_numbers() {
        let config = OccupancyMapConfig::default();
        // Centre (10, 20); the grid spans x 8..12, y 18..22, cells of 1 m, row 0 at the bottom.
        let others = [
            ([8.5, 18.5], [1.0, 0.0]),   // column 0, row 0 -> cell 0
            ([11.2, 18.1], [0.0, -1.0]), // column 3, row 0 -> cell 3
            ([10.5, 20.5], [0.5, 0.5]),  // column 2, row 2 -> cell 10
            ([9.9, 21.9], [-1.0, 0.25]), // column 1, row 3 -> cell 13
        ];
        let mut expected = [0.0f32; 48];
        for (cell, vx, vy) in [(0, 1.0, 0.0), (3, 0.0, -1.0), (10, 0.5, 0.5), (13, -1.0, 0.25)] {
            expected[cell] = 1.0;
            expected[16 + cell] = vx;
            expected[32 + cell] = vy;
        }
        assert_eq!(map(&config, &others), expected);
    }

    #[test]
    fn borders_outside_and_shared_cells_behave_as_documented() {
        let config = OccupancyMapConfig::default();
        // On the inner border x = 10 (between columns 1 and 2): the cell to the right.
        let m = map(&config, &[([10.0, 18.5], [1.0, 1.0])]);
        assert_eq!(m[2], 1.0);
        // On the lower-left outer corner: inside (cell 0); on the upper-right one: outside.
        assert_eq!(map(&config, &[([8.0, 18.0], [0.0, 0.0])])[0], 1.0);
        assert!(map(&config, &[([12.0, 22.0], [1.0, 1.0])]).iter().all(|&x| x == 0.0));
        // Outside the grid entirely: dropped.
        assert!(map(&config, &[([30.0, 20.0], [1.0, 1.0])]).iter().all(|&x| x == 0.0));
        // Two agents in one cell: occupancy 1, velocity their mean.
        let m = map(&config, &[([8.2, 18.2], [1.0, 0.0]), ([8.8, 18.8], [0.0, 0.5])]);
        assert_eq!((m[0], m[16], m[32]), (1.0, 0.5, 0.25));
    }

    #[test]
    fn the_heading_frame_rotates_positions_and_velocities() {
        let config = OccupancyMapConfig { frame: MapFrame::Heading, ..Default::default() };
        // Heading north: an agent 1.5 m north (ahead) moving north lands at +x, moving +x.
        let mut out = Vec::new();
        let north = std::f64::consts::FRAC_PI_2;
        occupancy_map(&config, [0.0, 0.0], north, [([0.0, 1.5], [0.0, 1.0])], &Walls::default(), &mut out);
        let cell = config.cell_of([1.5, 0.0]).unwrap();
        assert_eq!(out[cell], 1.0);
        assert!((out[16 + cell] - 1.0).abs() < 1e-6 && out[32 + cell].abs() < 1e-6);
    }

    #[test]
    fn the_walls_channel_marks_the_cells_a_wall_crosses_and_turns_with_the_heading_frame() {
        // A wall along x = 11.5 from y = 17 to 23: through column 3 of the grid round (10, 20).
        let walls = Walls::new(&[vec![[11.5, 17.0], [11.5, 23.0]]]);
        let config = OccupancyMapConfig { walls: true, ..Default::default() };
        let mut out = Vec::new();
        occupancy_map(&config, [10.0, 20.0], 0.0, [], &walls, &mut out);
        assert_eq!(out.len(), 64);
        let marked: Vec<usize> = (0..16).filter(|&c| out[48 + c] == 1.0).collect();
        assert_eq!(marked, [3, 7, 11, 15], "column 3, every row");
        assert!(out[..48].iter().all(|&x| x == 0.0), "the other channels see no agent");
        // Off, the map is the paper's 48 numbers whatever the walls.
        let paper = OccupancyMapConfig::default();
        occupancy_map(&paper, [10.0, 20.0], 0.0, [], &walls, &mut out);
        assert_eq!(out.len(), 48);
        // Heading north, the wall 1.5 m east is on the human's right: row 0 (y < -1 in its frame).
        let turned = OccupancyMapConfig { frame: MapFrame::Heading, ..config };
        occupancy_map(&turned, [10.0, 20.0], std::f64::consts::FRAC_PI_2, [], &walls, &mut out);
        let marked: Vec<usize> = (0..16).filter(|&c| out[48 + c] == 1.0).collect();
        assert_eq!(marked, [0, 1, 2, 3]);
        // Inside a solid block the cells are walls though no edge crosses them.
        let block = Walls::new(&[vec![[0.0, 0.0], [20.0, 0.0], [20.0, 40.0], [0.0, 40.0]]]);
        occupancy_map(&config, [10.0, 20.0], 0.0, [], &block, &mut out);
        assert!(out[48..].iter().all(|&x| x == 1.0));
    }

    #[test]
    fn maps_with_walls_reshape_to_the_paper_s_three_channels_and_other_grids_do_not() {
        let paper = OccupancyMapConfig::default();
        let walled = OccupancyMapConfig { walls: true, ..paper.clone() };
        let maps: Vec<f32> = (0..128).map(|i| i as f32).collect();
        let three = maps_as(&maps, &walled, &paper).unwrap();
        assert_eq!(three.len(), 96);
        assert_eq!(&three[..48], &maps[..48]);
        assert_eq!(&three[48..], &maps[64..112], "the second human's first three channels");
        assert!(matches!(maps_as(&maps[..96], &paper, &paper), Some(std::borrow::Cow::Borrowed(_))));
        let finer = OccupancyMapConfig { cell_size: 0.5, ..paper.clone() };
        assert!(maps_as(&maps, &walled, &finer).is_none());
        assert!(maps_as(&maps[..96], &paper, &walled).is_none(), "no walls channel to make up");
    }
}
