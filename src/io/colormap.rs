//! The one colormap of the project (recordings, renderings and the linear theory's maps): viridis
//! (perceptually uniform, lightness rising monotonically from dark purple to yellow), sampled at
//! [`LEVELS`] levels over a range fixed for the whole picture.
//!
//! The levels are a degree-6 polynomial fit to matplotlib's viridis (per channel, in t in [0, 1];
//! coefficients of the widely used public-domain fit), within 0.02 of the reference table; see the
//! tests. [`LEVELS`] = 240 leaves 16 entries of a 256-colour GIF palette for the greys of text.

/// Number of colour levels.
pub const LEVELS: usize = 240;

/// Polynomial coefficients c0..c6 of r, g, b in t.
const COEFFS: [[f64; 3]; 7] = [
    [
        0.277_727_327_223_417_7,
        0.005_407_344_544_966_578,
        0.334_099_805_335_306_1,
    ],
    [0.105_093_043_108_577_4, 1.404_613_529_898_575, 1.384_590_162_594_685],
    [
        -0.330_861_828_725_556_3,
        0.214_847_559_468_213,
        0.095_095_163_028_236_59,
    ],
    [-4.634_230_498_983_486, -5.799_100_973_351_585, -19.332_440_956_279_87],
    [6.228_269_936_347_081, 14.179_933_366_805_09, 56.690_552_600_681_05],
    [4.776_384_997_670_288, -13.745_145_377_746_01, -65.353_032_633_372_34],
    [-5.435_455_855_934_631, 4.645_852_612_178_535, 26.312_435_249_583_2],
];

/// viridis at t in [0, 1] (clamped), channels in [0, 1].
pub fn viridis(t: f64) -> [f64; 3] {
    let t = t.clamp(0.0, 1.0);
    let mut c = [0.0; 3];
    for (k, ch) in c.iter_mut().enumerate() {
        *ch = COEFFS
            .iter()
            .rev()
            .fold(0.0, |acc, row| acc * t + row[k])
            .clamp(0.0, 1.0);
    }
    c
}

/// lambda3 in `[lo, hi]` mapped to [`LEVELS`] viridis colours; values outside are clamped.
#[derive(Clone, Debug, PartialEq)]
pub struct Colormap {
    /// value of the first level
    pub lo: f64,
    /// value of the last level
    pub hi: f64,
    lut: Vec<[u8; 3]>,
}

impl Colormap {
    /// The map over `[lo, hi]`; `lo < hi`, both finite, is the caller's contract.
    pub fn new(lo: f64, hi: f64) -> Self {
        let lut = (0..LEVELS)
            .map(|i| {
                let c = viridis(i as f64 / (LEVELS - 1) as f64);
                c.map(|v| (v * 255.0).round() as u8)
            })
            .collect();
        Self { lo, hi, lut }
    }

    /// The level of `v`: 0 at or below `lo`, LEVELS - 1 at or above `hi` (and for NaN, 0).
    pub fn level(&self, v: f64) -> u8 {
        let s = (v - self.lo) / (self.hi - self.lo) * (LEVELS - 1) as f64;
        // `as` saturates and maps NaN to 0
        s.round().clamp(0.0, (LEVELS - 1) as f64) as u8
    }

    /// The colour of `v`.
    pub fn rgb(&self, v: f64) -> [u8; 3] {
        self.lut[self.level(v) as usize]
    }

    /// The colours of the levels, in order.
    pub fn levels(&self) -> &[[u8; 3]] {
        &self.lut
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// matplotlib's viridis sampled at five points (its 256-entry table at 0, 64, 128, 191, 255),
    /// the familiar #440154, #3b528b, #21918c, #5ec962, #fde725.
    const REFERENCE: [(f64, [u8; 3]); 5] = [
        (0.0, [0x44, 0x01, 0x54]),
        (64.0 / 255.0, [0x3b, 0x52, 0x8b]),
        (128.0 / 255.0, [0x21, 0x91, 0x8c]),
        (191.0 / 255.0, [0x5e, 0xc9, 0x62]),
        (1.0, [0xfd, 0xe7, 0x25]),
    ];

    #[test]
    fn fit_matches_reference_viridis() {
        for (t, want) in REFERENCE {
            let got = viridis(t);
            for k in 0..3 {
                let w = want[k] as f64 / 255.0;
                assert!((got[k] - w).abs() < 0.02, "t = {t}: {got:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn lightness_rises_monotonically() {
        // Rec. 709 luma as a proxy for lightness: a perceptual map never turns back
        let luma = |c: [u8; 3]| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
        let map = Colormap::new(0.0, 1.0);
        for w in map.levels().windows(2) {
            assert!(luma(w[1]) >= luma(w[0]) - 0.5, "{:?} -> {:?}", w[0], w[1]);
        }
        assert!(luma(map.levels()[LEVELS - 1]) - luma(map.levels()[0]) > 150.0);
    }

    #[test]
    fn levels_clamp_and_round() {
        let map = Colormap::new(0.5, 1.5);
        assert_eq!(map.level(0.0), 0);
        assert_eq!(map.level(0.5), 0);
        assert_eq!(map.level(1.5), (LEVELS - 1) as u8);
        assert_eq!(map.level(9.0), (LEVELS - 1) as u8);
        assert_eq!(map.level(f64::NAN), 0);
        assert_eq!(map.level(1.0), ((LEVELS - 1) as f64 / 2.0).round() as u8);
        assert_eq!(map.rgb(1.5), map.levels()[LEVELS - 1]);
    }
}
