//! How a cluster's colours spread: a coarse histogram, so that a target of a known colour
//! is made out in a cluster where it touches an object of another colour (a mean colour
//! between the two matches neither).

/// Levels per channel.
pub const COLOUR_LEVELS: usize = 8;

/// Bins of the histogram: every combination of the channels' levels.
pub const COLOUR_BINS: usize = COLOUR_LEVELS * COLOUR_LEVELS * COLOUR_LEVELS;

const STEP: usize = 256 / COLOUR_LEVELS;

/// Points per colour bin, only the bins that hold any, in bin order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ColourHistogram {
    bins: Vec<(u16, u32)>,
}

fn bin_of(c: [u8; 3]) -> usize {
    let level = |v: u8| usize::from(v) / STEP;
    (level(c[0]) * COLOUR_LEVELS + level(c[1])) * COLOUR_LEVELS + level(c[2])
}

fn centre_of(bin: usize) -> [f32; 3] {
    let level = |l: usize| (l * STEP + STEP / 2) as f32;
    [
        level(bin / (COLOUR_LEVELS * COLOUR_LEVELS)),
        level(bin / COLOUR_LEVELS % COLOUR_LEVELS),
        level(bin % COLOUR_LEVELS),
    ]
}

impl ColourHistogram {
    /// The histogram of `colours`.
    pub fn of(colours: impl IntoIterator<Item = [u8; 3]>) -> Self {
        Self::with_mean(colours).1
    }

    /// The mean of `colours` (each channel's sum over their count, rounded down; black
    /// when there are none) and their histogram, in one pass.
    pub fn with_mean(colours: impl IntoIterator<Item = [u8; 3]>) -> ([u8; 3], Self) {
        let mut dense = vec![0u32; COLOUR_BINS];
        let (mut sum, mut n) = ([0u64; 3], 0u64);
        for c in colours {
            let bin = &mut dense[bin_of(c)];
            *bin = bin.saturating_add(1);
            for (acc, v) in sum.iter_mut().zip(c) {
                *acc += u64::from(v);
            }
            n += 1;
        }
        let n = n.max(1);
        let mean = [(sum[0] / n) as u8, (sum[1] / n) as u8, (sum[2] / n) as u8];
        let bins = dense
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(b, n)| (b as u16, *n))
            .collect();
        (mean, Self { bins })
    }

    /// Each bin's count times `factor` (saturating): the histogram of points each standing
    /// for `factor` pixels.
    pub fn scaled(&self, factor: u32) -> Self {
        Self {
            bins: self
                .bins
                .iter()
                .map(|&(b, n)| (b, n.saturating_mul(factor)))
                .collect(),
        }
    }

    /// Points counted.
    pub fn total(&self) -> u32 {
        self.bins.iter().map(|b| b.1).sum()
    }

    /// Points in the bins whose centre lies within `tolerance` (RGB distance) of `colour`.
    pub fn near(&self, colour: [u8; 3], tolerance: f32) -> u32 {
        self.bins
            .iter()
            .filter(|(b, _)| {
                let c = centre_of(usize::from(*b));
                let d2: f32 = (0..3).map(|k| (c[k] - f32::from(colour[k])).powi(2)).sum();
                d2 <= tolerance * tolerance
            })
            .map(|b| b.1)
            .sum()
    }
}

/// How far apart the hues of two colours are, whatever their brightness: the L1 distance
/// of their chromaticities (each channel over the channels' sum), 0 to 2. A face in shade
/// and the same face in light are 0 apart; pure red and pure green are 2 apart. Black has
/// the chromaticity of grey.
pub fn hue_distance(a: [u8; 3], b: [u8; 3]) -> f32 {
    let chroma = |c: [u8; 3]| {
        let sum: f32 = c.iter().map(|&v| f32::from(v)).sum();
        if sum <= 0.0 {
            [1.0 / 3.0; 3]
        } else {
            c.map(|v| f32::from(v) / sum)
        }
    };
    let (a, b) = (chroma(a), chroma(b));
    (0..3).map(|k| (a[k] - b[k]).abs()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn issue_16_a_red_part_of_an_orange_and_red_cluster_is_counted() {
        let red = [200u8, 30, 30];
        let orange = [240u8, 140, 20];
        let h = ColourHistogram::of(std::iter::repeat_n(red, 300).chain(std::iter::repeat_n(orange, 700)));
        assert_eq!(h.total(), 1000);
        assert_eq!(h.near(red, 60.0), 300);
        assert_eq!(h.near(orange, 60.0), 700);
        assert_eq!(h.near([0, 0, 255], 60.0), 0);
        assert_eq!(ColourHistogram::default().total(), 0);
        let (mean, _) = ColourHistogram::with_mean([[10, 20, 30], [11, 21, 31]]);
        assert_eq!(mean, [10, 20, 30], "each channel's mean, rounded down");
    }

    #[test]
    fn a_colour_in_shade_has_the_same_hue() {
        assert!(hue_distance([200, 100, 50], [100, 50, 25]) < 1e-6);
        assert!(hue_distance([0, 0, 0], [90, 90, 90]) < 1e-6);
        let red_green = hue_distance([255, 0, 0], [0, 255, 0]);
        assert!((red_green - 2.0).abs() < 1e-6, "{red_green}");
        // Brown and red: both warm, yet 0.57 apart.
        let brown_red = hue_distance([120, 80, 40], [220, 30, 30]);
        assert!((brown_red - 0.571).abs() < 0.01, "{brown_red}");
    }
}
