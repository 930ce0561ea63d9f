//! The JSON lines the studies print (`rummage grid-study --json`), one record per line.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// One exploration of one placement (`--per-placement`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridRunLine {
    /// Object cells, 0-based, row-major, row 0 nearest the camera.
    pub placement: Vec<usize>,
    /// Actions executed.
    pub actions: usize,
    /// Cells still unknown at the end.
    pub unknown: u64,
    /// Whether every cell became known.
    pub complete: bool,
    /// `explored`, `no_moves_left`, `no_informative_sequence` or `action_cap`.
    pub end: String,
    /// Planning time of the whole exploration, milliseconds.
    pub plan_ms: f64,
    /// The horizon of every plan executed, in order.
    pub horizons: Vec<usize>,
}

/// The summary of every placement with one object count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridSummaryLine {
    /// Grid rows.
    pub rows: usize,
    /// Grid columns.
    pub cols: usize,
    /// Objects per placement.
    pub objects: usize,
    /// `adaptive`, `fixed`, `greedy` or `random`.
    pub planner: String,
    /// H0 (adaptive), H (fixed, random) or 1 (greedy).
    pub horizon: usize,
    /// Placements explored.
    pub placements: usize,
    /// Mean actions per exploration.
    pub mean_actions: f64,
    /// Mean cells left unknown.
    pub mean_unknown: f64,
    /// Share of explorations that made every cell known.
    pub complete_fraction: f64,
    /// Mean planning time of a whole exploration, milliseconds.
    pub mean_plan_ms: f64,
    /// How many plans each horizon produced, over every placement (keys are horizons).
    pub horizon_use: BTreeMap<String, usize>,
    /// How many explorations ended each way (every end named, zero counts included).
    pub ends: BTreeMap<String, usize>,
    /// Its actions against the oracle's on the same placements (a planner other than the
    /// oracle, when `oracle` ran in the same study).
    /// (Always written, `null` when absent: bincode has no optional fields.)
    #[serde(default)]
    pub versus_oracle: Option<GridVersusOracle>,
}

/// A grid planner against the omniscient oracle, placement by placement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridVersusOracle {
    /// Placements the oracle explored completely.
    pub placements: usize,
    /// Of those, the ones this planner explored completely too.
    pub explored: usize,
    /// Its actions over those `placements` divided by the oracle's (1.0 is the best
    /// possible; a run that did not finish counts with the actions it took).
    pub actions_ratio: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Encoding, decode, encode};

    fn summary() -> GridSummaryLine {
        GridSummaryLine {
            rows: 3,
            cols: 4,
            objects: 2,
            planner: "adaptive".into(),
            horizon: 2,
            placements: 1,
            mean_actions: 1.5,
            mean_unknown: 0.0,
            complete_fraction: 1.0,
            mean_plan_ms: 0.25,
            horizon_use: BTreeMap::from([("2".into(), 1)]),
            ends: BTreeMap::from([("explored".into(), 1)]),
            versus_oracle: None,
        }
    }

    #[test]
    fn summary_json_golden() {
        let json = String::from_utf8(encode(&summary(), Encoding::Json).unwrap()).unwrap();
        assert_eq!(
            json,
            r#"{"rows":3,"cols":4,"objects":2,"planner":"adaptive","horizon":2,"placements":1,"mean_actions":1.5,"mean_unknown":0.0,"complete_fraction":1.0,"mean_plan_ms":0.25,"horizon_use":{"2":1},"ends":{"explored":1},"versus_oracle":null}"#
        );
    }

    #[test]
    fn run_line_roundtrips_in_both_encodings() {
        let line = GridRunLine {
            placement: vec![0, 5, 11],
            actions: 3,
            unknown: 0,
            complete: true,
            end: "explored".into(),
            plan_ms: 0.125,
            horizons: vec![2, 2, 3],
        };
        for encoding in [Encoding::Bincode, Encoding::Json] {
            let bytes = encode(&line, encoding).unwrap();
            assert_eq!(decode::<GridRunLine>(&bytes, encoding).unwrap(), line);
        }
    }

    #[test]
    fn run_line_bincode_golden() {
        let line = GridRunLine {
            placement: vec![1, 2],
            actions: 1,
            unknown: 0,
            complete: true,
            end: "ok".into(),
            plan_ms: 0.5,
            horizons: vec![1],
        };
        let bytes = encode(&line, Encoding::Bincode).unwrap();
        // varint lengths and integers, a bool byte, an f64 in little-endian.
        let expected: Vec<u8> = [
            vec![2, 1, 2, 1, 0, 1, 2, b'o', b'k'],
            0.5f64.to_le_bytes().to_vec(),
            vec![1, 1],
        ]
        .concat();
        assert_eq!(bytes, expected);
    }

    #[test]
    fn trailing_bytes_are_an_error() {
        let mut bytes = encode(&summary(), Encoding::Bincode).unwrap();
        bytes.push(0);
        assert!(matches!(
            decode::<GridSummaryLine>(&bytes, Encoding::Bincode),
            Err(crate::CodecError::TrailingBytes(1))
        ));
    }
}

/// One line of `rummage sim-study --json`: one planner at one object count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimSummaryLine {
    /// `adaptive`, `greedy` or `random`.
    pub planner: String,
    /// Objects besides the target.
    pub objects: usize,
    /// Scenes run.
    pub scenes: usize,
    /// Share of the scenes whose target the planner brought into view.
    pub found_fraction: f64,
    /// Actions executed per scene, mean over the scenes where it was found (all scenes
    /// when it never was).
    pub mean_actions: f64,
    /// Observe-plan iterations per scene, mean over the same scenes.
    pub mean_iterations: f64,
    /// Mean planning time per iteration, milliseconds.
    pub mean_plan_ms: f64,
    /// Scenes per outcome, by its name ([`SimOutcome::as_str`]).
    #[serde(default)]
    pub outcomes: BTreeMap<String, usize>,
    /// Its actions against adaptive's on the same scenes (a planner other than adaptive,
    /// when adaptive ran in the same study).
    /// (Always written, `null` when absent: bincode has no optional fields.)
    #[serde(default)]
    pub versus_adaptive: Option<VersusAdaptive>,
    /// Median planning time per iteration, milliseconds.
    #[serde(default)]
    pub plan_ms_median: f64,
    /// 99th percentile of the planning time per iteration (nearest rank), milliseconds.
    #[serde(default)]
    pub plan_ms_p99: f64,
    /// Its actions against the oracle's (a planner other than the oracle, when `oracle`
    /// ran in the same study).
    /// (Always written, `null` when absent: bincode has no optional fields.)
    #[serde(default)]
    pub versus_oracle: Option<VersusOracle>,
}

/// A shelf planner against the oracle (which knows where the target is), scene by scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VersusOracle {
    /// Scenes where the oracle found the target.
    pub oracle_found: usize,
    /// Of those, the scenes where this planner found it too.
    pub found: usize,
    /// Its actions over those `found` scenes divided by the oracle's (1.0 is the best
    /// possible).
    pub actions_ratio: f64,
}

/// A planner's actions against adaptive's, scene by scene (the paper's Fig. 3 plots the
/// first ratio for random).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VersusAdaptive {
    /// Scenes where adaptive found the target.
    pub scenes: usize,
    /// Its actions over those scenes divided by adaptive's. A run that did not find the
    /// target counts with the actions it took: where the iteration budget stopped it, it
    /// would have needed more, so the ratio is a lower bound.
    pub actions_ratio: f64,
    /// Scenes where both found the target.
    pub both_found_scenes: usize,
    /// Its actions over those scenes divided by adaptive's (biased toward the scenes it
    /// finds quickly when the iteration budget cuts it off often).
    pub both_found_ratio: f64,
}

/// One closed-loop run of `rummage sim-study --per-scene` (before the summaries).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimEpisodeLine {
    /// `adaptive`, `greedy` or `random`.
    pub planner: String,
    /// Objects besides the target.
    pub objects: usize,
    /// Scene index within the object count.
    pub scene: usize,
    /// The seed that draws the scene and the noise: `rummage demo --seed S --objects N`
    /// replays it through the daemon.
    pub seed: u64,
    /// Whether the daemon saw the target.
    pub found: bool,
    /// How it ended ([`SimOutcome`]).
    pub outcome: SimOutcome,
    /// Actions executed (attempted).
    pub actions: u32,
    /// Of those, the ones that failed.
    pub failed_actions: u32,
    /// Observe-plan iterations.
    pub iterations: u32,
    /// Target pixels in the last frame (ground truth).
    pub target_pixels: usize,
}

/// How one simulated search ended, by its name in the JSON lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimOutcome {
    /// The daemon saw the target.
    Found,
    /// The target was in view (at least 200 of its pixels) but no cluster matched it.
    NotRecognised,
    /// The iteration budget ran out while plans were still being made.
    Iterations,
    /// The last plan: no hidden target sample left.
    Explored,
    /// The last plan: no valid move left.
    NoMovesLeft,
    /// The last plan: nothing up to the horizon cap reveals anything.
    NoInformativePlan,
}

impl SimOutcome {
    /// Its name in the JSON lines (`found`, `not_recognised`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Found => "found",
            Self::NotRecognised => "not_recognised",
            Self::Iterations => "iterations",
            Self::Explored => "explored",
            Self::NoMovesLeft => "no_moves_left",
            Self::NoInformativePlan => "no_informative_plan",
        }
    }
}

impl std::fmt::Display for SimOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

#[cfg(test)]
mod issue_16 {
    use super::*;
    use crate::{Encoding, decode, encode};

    #[test]
    fn issue_16_summary_lines_round_trip_in_bincode_with_and_without_comparisons() {
        let sim = SimSummaryLine {
            planner: "belief".into(),
            objects: 6,
            scenes: 2,
            found_fraction: 1.0,
            mean_actions: 1.5,
            mean_iterations: 2.5,
            mean_plan_ms: 60.0,
            outcomes: BTreeMap::from([("found".into(), 2)]),
            versus_adaptive: None,
            plan_ms_median: 55.0,
            plan_ms_p99: 90.0,
            versus_oracle: Some(VersusOracle {
                oracle_found: 2,
                found: 2,
                actions_ratio: 1.5,
            }),
        };
        for encoding in [Encoding::Bincode, Encoding::Json] {
            let bytes = encode(&sim, encoding).unwrap();
            assert_eq!(decode::<SimSummaryLine>(&bytes, encoding).unwrap(), sim);
        }
    }
}
