//! The one palette: the empowerment colour scale, the humans', the robot's, discomfort's and each
//! policy's colours, shared by the visualiser (`gui::palette` turns them into egui colours), the
//! rendered GIFs and plots (`picture`) and the experiment's figures, so a GIF looks like the window
//! and a figure's SARL is the legend's SARL.

/// Empowerment values (nats) mapped onto the scale; outside values take its ends.
pub const EMPOWERMENT_RANGE: (f32, f32) = (0.0, 4.0);

/// Viridis-like stops: low empowerment dark purple, high bright yellow.
const STOPS: [[f32; 3]; 5] = [
    [0.267, 0.005, 0.329],
    [0.231, 0.322, 0.545],
    [0.129, 0.569, 0.549],
    [0.369, 0.788, 0.384],
    [0.992, 0.906, 0.145],
];

/// The colour of `t` in [0, 1] (linear RGB components in [0, 1]).
pub fn scale(t: f32) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f32;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f32;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f]
}

/// Where `value` sits on the scale, in [0, 1].
pub fn position(value: f32) -> f32 {
    ((value - EMPOWERMENT_RANGE.0) / (EMPOWERMENT_RANGE.1 - EMPOWERMENT_RANGE.0)).clamp(0.0, 1.0)
}

/// The colour of empowerment `value` as 8-bit RGB.
pub fn rgb8(value: f32) -> [u8; 3] {
    scale(position(value)).map(|c| (c * 255.0) as u8)
}

/// A measure's colour scale: the legend's name for it and the values (nats) its ends stand for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColourScale {
    pub name: &'static str,
    pub range: (f32, f32),
}

impl ColourScale {
    /// The learned estimators' scale.
    pub const PAPER: ColourScale = ColourScale { name: "empowerment", range: EMPOWERMENT_RANGE };
    /// The exact references' scale: 0 to ln 33 (every one of 33 actions distinct).
    pub const EXACT_MAX: f32 = 3.496_507_6;

    /// The colour of `value` on this scale, as 8-bit RGB.
    pub fn rgb8(&self, value: f32) -> [u8; 3] {
        let (lo, hi) = self.range;
        scale(((value - lo) / (hi - lo)).clamp(0.0, 1.0)).map(|c| (c * 255.0) as u8)
    }
}

/// A distinct colour per human for lines and numbers (golden-angle hues, HSL s 0.65 l 0.5), 8-bit RGB.
pub fn human_rgb8(i: usize) -> [u8; 3] {
    let hue = (i as f32 * 137.508) % 360.0;
    let (s, l) = (0.65f32, 0.5f32);
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let h = hue / 60.0;
    let x = c * (1.0 - (h % 2.0 - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    [r, g, b].map(|v| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8)
}

/// The robot's blue, and its pale form while invisible to the humans (8-bit RGB).
pub const ROBOT_RGB8: [u8; 3] = [31, 120, 217];
pub const ROBOT_HIDDEN_RGB8: [u8; 3] = [149, 189, 230];
/// Discomfort (the robot too close): the ring in the scene, the marks under the plots.
pub const DISCOMFORT_RGB8: [u8; 3] = [220, 30, 30];
/// Walls: their edges, and the inside of a solid polygon.
pub const WALL_RGB8: [u8; 3] = [64, 64, 70];
pub const WALL_FILL_RGB8: [u8; 3] = [178, 178, 184];
/// How thick (m) a wall's edge is drawn.
pub const WALL_WIDTH: f64 = 0.1;

/// A visibility setting's colour in figures (the trade-off curve): invisible dark blue, visible
/// purple, apart from every policy's.
pub fn setting_rgb8(visible: bool) -> [u8; 3] {
    if visible { [117, 52, 160] } else { [20, 60, 120] }
}

/// matplotlib's tab10 (the paper's plots): policies' colours in figures, compare panes' colours.
const TAB10: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// A policy's colour in figures (matplotlib's first four, as the paper's plots), grey for others.
pub fn policy_rgb8(name: &str) -> [u8; 3] {
    match name {
        "orca" => TAB10[0],
        "sac" => TAB10[1],
        "sarl" => TAB10[2],
        "linear" => TAB10[3],
        "sac-walls" => TAB10[8],
        "sarl-walls" => TAB10[9],
        "sarl-e" => TAB10[4],
        _ => [100, 100, 100],
    }
}

/// A compare pane's colour (its frame, title and lines): tab10 without its red, which is
/// discomfort's.
pub fn pane_rgb8(pane: usize) -> [u8; 3] {
    [TAB10[0], TAB10[1], TAB10[2], TAB10[4]][pane % 4]
}

/// The visualiser's text for a notice (a value ignored, a caveat such as an estimator outside its
/// domain): amber on the light panel.
pub const NOTICE_RGB8: [u8; 3] = [150, 90, 0];
/// The human the teaching view is about, at the centre of its drawings.
pub const SELF_RGB8: [u8; 3] = [30, 120, 220];
/// Options kept: a way to move that is free, a human with more options than in the reference pane.
pub const FREE_RGB8: [u8; 3] = [40, 160, 70];
