//! Pieces every command's human-readable report shares: medians over `--repeat` runs and
//! the line that describes one planned action.

use rummage_schemas::plan::PlannedAction;

/// The median (upper middle) of `values`; 0 when there are none.
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// `<number>. <kind> object <id> with the <arm> arm: (x, y) -> (x, y), reveals <gain>`.
pub fn action_line(number: usize, a: &PlannedAction) -> String {
    format!(
        "{number}. {} object {} with the {} arm: ({:.3}, {:.3}) -> ({:.3}, {:.3}), reveals {:.3}",
        a.kind,
        a.object,
        a.arm,
        a.from.position[0],
        a.from.position[1],
        a.to.position[0],
        a.to.position[1],
        a.gain
    )
}
