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
}
