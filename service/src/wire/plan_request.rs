//! A plan request's parameters checked against the ranges the service allows, before they
//! become the engine's plan settings.

use rummage_schemas::bus::PlanRequest;

/// The largest horizon a request may ask for (the search grows exponentially with it).
pub const MAX_HORIZON: u8 = 4;
/// The most target samples a request may ask for.
pub const MAX_TARGET_SAMPLES: u32 = 200_000;
/// The most destinations per object a request may ask for.
pub const MAX_PLACEMENT_SAMPLES: u32 = 1_000;
/// The longest deadline, milliseconds.
pub const MAX_DEADLINE_MS: u32 = 600_000;
/// The largest prior of unseen objects, per metre (one object every millimetre).
pub const MAX_HIDDEN_DENSITY_PER_M: f32 = 1_000.0;

/// A plan request parameter out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanRequestError {
    /// The target's size is not three lengths in (0, 1] m.
    #[error("target size {0:?} must be three lengths in (0, 1] m")]
    TargetSize([f32; 3]),
    /// The first horizon is not in 1..=MAX_HORIZON.
    #[error("horizon {0} is not in 1..={MAX_HORIZON}")]
    Horizon(u8),
    /// The horizon cap is below the first horizon or above MAX_HORIZON.
    #[error("max_horizon {max_horizon} is not in {horizon}..={MAX_HORIZON}")]
    MaxHorizon {
        /// The cap asked for.
        max_horizon: u8,
        /// The first horizon.
        horizon: u8,
    },
    /// Target samples not in 1..=MAX_TARGET_SAMPLES.
    #[error("target_samples {0} is not in 1..={MAX_TARGET_SAMPLES}")]
    TargetSamples(u32),
    /// Destinations per object not in 1..=MAX_PLACEMENT_SAMPLES.
    #[error("placement_samples {0} is not in 1..={MAX_PLACEMENT_SAMPLES}")]
    PlacementSamples(u32),
    /// A deadline not in 1..=MAX_DEADLINE_MS.
    #[error("deadline_ms {0} is not in 1..={MAX_DEADLINE_MS}")]
    Deadline(u32),
    /// A prior of unseen objects that is not a number in 0..=MAX_HIDDEN_DENSITY_PER_M.
    #[error("hidden_density_per_m {0} is not in 0..={MAX_HIDDEN_DENSITY_PER_M}")]
    HiddenDensity(f32),
}

/// Checks a plan request's parameters.
pub fn check_plan(request: &PlanRequest) -> Result<(), PlanRequestError> {
    let size = request.target.size;
    if !size.iter().all(|s| s.is_finite() && *s > 0.0 && *s <= 1.0) {
        return Err(PlanRequestError::TargetSize(size));
    }
    if request.horizon == 0 || request.horizon > MAX_HORIZON {
        return Err(PlanRequestError::Horizon(request.horizon));
    }
    if request.max_horizon < request.horizon || request.max_horizon > MAX_HORIZON {
        return Err(PlanRequestError::MaxHorizon {
            max_horizon: request.max_horizon,
            horizon: request.horizon,
        });
    }
    if request.target_samples == 0 || request.target_samples > MAX_TARGET_SAMPLES {
        return Err(PlanRequestError::TargetSamples(request.target_samples));
    }
    if request.placement_samples == 0 || request.placement_samples > MAX_PLACEMENT_SAMPLES {
        return Err(PlanRequestError::PlacementSamples(request.placement_samples));
    }
    if request.deadline_ms == 0 || request.deadline_ms > MAX_DEADLINE_MS {
        return Err(PlanRequestError::Deadline(request.deadline_ms));
    }
    if let Some(d) = request.hidden_density_per_m
        && !(0.0..=MAX_HIDDEN_DENSITY_PER_M).contains(&d)
    {
        return Err(PlanRequestError::HiddenDensity(d));
    }
    Ok(())
}

/// The engine's prior of unseen objects for a wire density (`None`: learnt).
pub fn engine_density(per_m: Option<f32>) -> crate::planner::shelf::DensityPrior {
    use crate::planner::shelf::DensityPrior;
    per_m.map_or(DensityPrior::Learnt, |d| DensityPrior::Fixed(f64::from(d)))
}

/// The engine's strategy for a wire strategy and the horizon range `horizon..=max_horizon`.
pub fn engine_strategy(
    strategy: rummage_schemas::plan::PlanStrategy,
    horizon: usize,
    max_horizon: usize,
) -> crate::planner::Strategy {
    use crate::planner::Strategy;
    use rummage_schemas::plan::PlanStrategy;
    match strategy {
        PlanStrategy::Adaptive => Strategy::Adaptive {
            initial: horizon,
            cap: Some(max_horizon),
        },
        PlanStrategy::Belief => Strategy::Belief {
            initial: horizon,
            cap: Some(max_horizon),
        },
    }
}

/// The engine's strategy a (checked) plan request asks for.
pub fn strategy(request: &PlanRequest) -> crate::planner::Strategy {
    engine_strategy(
        request.strategy,
        usize::from(request.horizon),
        usize::from(request.max_horizon),
    )
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // a test fails loudly
    use super::*;

    #[test]
    fn absurd_plan_parameters_are_refused() {
        let ok = PlanRequest::for_target([0.04, 0.04, 0.1]);
        assert_eq!(check_plan(&ok), Ok(()));
        // The words docs/protocol.md quotes.
        let deep = PlanRequest {
            horizon: 50,
            max_horizon: 50,
            ..ok.clone()
        };
        assert_eq!(
            check_plan(&deep).unwrap_err().to_string(),
            "horizon 50 is not in 1..=4"
        );
        let cases = [
            PlanRequest {
                horizon: 50,
                max_horizon: 50,
                ..ok.clone()
            },
            PlanRequest {
                target_samples: 0,
                ..ok.clone()
            },
            PlanRequest {
                max_horizon: 0,
                ..ok.clone()
            },
            PlanRequest {
                deadline_ms: 0,
                ..ok.clone()
            },
            PlanRequest::for_target([-0.04, 0.04, 0.1]),
            PlanRequest::for_target([f32::NAN, 0.04, 0.1]),
            PlanRequest {
                hidden_density_per_m: Some(f32::NAN),
                ..ok.clone()
            },
            PlanRequest {
                hidden_density_per_m: Some(-1.0),
                ..ok.clone()
            },
            PlanRequest {
                hidden_density_per_m: Some(f32::INFINITY),
                ..ok.clone()
            },
        ];
        for case in cases {
            assert!(check_plan(&case).is_err(), "{case:?}");
        }
    }

    #[test]
    fn issue_16_the_request_names_the_engine_strategy() {
        use crate::planner::Strategy;
        use rummage_schemas::plan::PlanStrategy;
        let mut request = PlanRequest::for_target([0.04, 0.04, 0.1]);
        assert_eq!(
            strategy(&request),
            Strategy::Belief {
                initial: 1,
                cap: Some(3)
            },
            "belief by default"
        );
        request.strategy = PlanStrategy::Adaptive;
        assert_eq!(
            strategy(&request),
            Strategy::Adaptive {
                initial: 1,
                cap: Some(3)
            }
        );
    }
}
