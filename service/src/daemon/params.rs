//! Plan request parameters checked against the ranges the daemon allows.

use rummage_schemas::bus::PlanRequest;

use super::error::RequestError;

/// The largest horizon a request may ask for (the search grows exponentially with it).
pub const MAX_HORIZON: u8 = 4;
/// The most target samples a request may ask for.
pub const MAX_TARGET_SAMPLES: u32 = 200_000;
/// The most destinations per object a request may ask for.
pub const MAX_PLACEMENT_SAMPLES: u32 = 1_000;
/// The longest deadline, milliseconds.
pub const MAX_DEADLINE_MS: u32 = 600_000;

/// Checks a plan request's parameters.
pub fn check_plan(request: &PlanRequest) -> Result<(), RequestError> {
    let bad = |m: String| Err(RequestError::InvalidParameter(m));
    let size = request.target.size;
    if !size.iter().all(|s| s.is_finite() && *s > 0.0 && *s <= 1.0) {
        return bad(format!("target size {size:?} must be three lengths in (0, 1] m"));
    }
    if request.horizon == 0 || request.horizon > MAX_HORIZON {
        return bad(format!("horizon {} is not in 1..={MAX_HORIZON}", request.horizon));
    }
    if request.max_horizon < request.horizon || request.max_horizon > MAX_HORIZON {
        return bad(format!(
            "max_horizon {} is not in {}..={MAX_HORIZON}",
            request.max_horizon, request.horizon
        ));
    }
    if request.target_samples == 0 || request.target_samples > MAX_TARGET_SAMPLES {
        return bad(format!(
            "target_samples {} is not in 1..={MAX_TARGET_SAMPLES}",
            request.target_samples
        ));
    }
    if request.placement_samples == 0 || request.placement_samples > MAX_PLACEMENT_SAMPLES {
        return bad(format!(
            "placement_samples {} is not in 1..={MAX_PLACEMENT_SAMPLES}",
            request.placement_samples
        ));
    }
    if request.deadline_ms == 0 || request.deadline_ms > MAX_DEADLINE_MS {
        return bad(format!(
            "deadline_ms {} is not in 1..={MAX_DEADLINE_MS}",
            request.deadline_ms
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absurd_plan_parameters_are_refused() {
        let ok = PlanRequest::for_target([0.04, 0.04, 0.1]);
        assert_eq!(check_plan(&ok), Ok(()));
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
        ];
        for case in cases {
            assert!(
                matches!(check_plan(&case), Err(RequestError::InvalidParameter(_))),
                "{case:?}"
            );
        }
    }
}
