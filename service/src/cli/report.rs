//! Pieces every command's report shares: medians over `--repeat` runs, the line that
//! describes one planned action, and a JSON line.

use std::io::Write;

use rummage_schemas::plan::PlannedAction;

use super::error::CliError;

/// Writes `value` as one line of JSON; a value that does not encode is an error, not an
/// empty line.
pub fn json_line(out: &mut dyn Write, value: &impl serde::Serialize) -> Result<(), CliError> {
    let line = serde_json::to_string(value).map_err(CliError::Json)?;
    writeln!(out, "{line}")?;
    Ok(())
}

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
