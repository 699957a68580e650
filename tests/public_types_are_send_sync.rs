//! Compile-time check: the public model and analysis types can cross threads (rayon sweeps).

fn assert_send_sync<T: Send + Sync>() {}

#[test]
fn public_types_are_send_and_sync() {
    use prv::analysis::{AnalysisError, Axis, BoundaryPoint, Map2D};
    use prv::model::*;
    assert_send_sync::<VesselValve>();
    assert_send_sync::<VesselValvePipe>();
    assert_send_sync::<VesselValvePipeStiff>();
    assert_send_sync::<PhysicalValve>();
    assert_send_sync::<Dimensionless>();
    assert_send_sync::<ReferenceScales>();
    assert_send_sync::<ModelError>();
    assert_send_sync::<closed_form::vessel_valve::LinearStability>();
    assert_send_sync::<closed_form::pipe::PipeLinearisation>();
    assert_send_sync::<Axis>();
    assert_send_sync::<Map2D>();
    assert_send_sync::<BoundaryPoint>();
    assert_send_sync::<AnalysisError>();
    use prv::analysis::{EmergencyMap, SteadyState, Sweep, Verdict};
    assert_send_sync::<SteadyState>();
    assert_send_sync::<Sweep>();
    assert_send_sync::<EmergencyMap>();
    assert_send_sync::<Verdict>();
}
