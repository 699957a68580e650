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
    use prv::analysis::pipe::{
        PipeCase, PipeChartGrid, PipeChartPoint, PipeHopf, PointFailure, QBoundary, RootCount,
    };
    use prv::continuation::delay::hopf::{DdaeDerivatives, DdeDerivatives, LyapunovCoefficient};
    use prv::continuation::delay::hopf::{DelayHopfEigenvectors, DelayHopfPoint, HopfOptions};
    use prv::continuation::delay::roots::{DelayError, LinearDelaySystem, NeutralChain};
    use prv::continuation::delay::roots::{Root, RootOptions, Spectrum};
    assert_send_sync::<LinearDelaySystem>();
    assert_send_sync::<Spectrum>();
    assert_send_sync::<Root>();
    assert_send_sync::<RootOptions>();
    assert_send_sync::<NeutralChain>();
    assert_send_sync::<DelayError>();
    assert_send_sync::<HopfOptions>();
    assert_send_sync::<DelayHopfPoint>();
    assert_send_sync::<DelayHopfEigenvectors>();
    assert_send_sync::<LyapunovCoefficient>();
    assert_send_sync::<DdeDerivatives<'static, VesselValvePipeStiff>>();
    assert_send_sync::<DdaeDerivatives<'static, VesselValvePipe>>();
    assert_send_sync::<PipeCase>();
    assert_send_sync::<PipeChartGrid>();
    assert_send_sync::<PipeChartPoint>();
    assert_send_sync::<PointFailure>();
    assert_send_sync::<RootCount>();
    assert_send_sync::<PipeHopf>();
    assert_send_sync::<QBoundary>();
    use prv::analysis::pipe_boundaries::QBetaBoundaryPoint;
    use prv::analysis::pipe_boundaries::{CountRegion, DelayBoundaries, QBetaBoundaries};
    assert_send_sync::<QBetaBoundaryPoint>();
    assert_send_sync::<CountRegion>();
    assert_send_sync::<DelayBoundaries>();
    assert_send_sync::<QBetaBoundaries>();
}
